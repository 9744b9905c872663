<?xml version="1.0" encoding="UTF-8" ?>
<!-- A regular-wave flap flume (surfzone example, DualSPHysics XML): 6 m of still water 0.27 m
     deep, a flap (mkbound 1) hinged on the bed 0.265 m from the left wall making H = 0.08 m,
     T = 1.3 s waves (stroke at the still water level 0.170 m, H/S = 0.471: see
     surfzone waves regular with paddle flap), SWL gauges 1 and 2 wavelengths from the flap.
     No absorption at the far wall: waves reflected there reach the first gauge after about 9 s.
     dp = 0.01 m (H/dp = 8). -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <rhopgradient value="2" />
            <hswl value="0" auto="true" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="20" />
            <speedsound value="0" auto="true" />
            <coefh value="1" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.01">
                <pointmin x="-0.05" y="0" z="-0.05" />
                <pointmax x="6.05" y="0" z="0.7" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkbound mk="0" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="-0.03" y="-1" z="-0.03" />
                        <size x="6.06" y="2" z="0.63" />
                    </drawbox>
                    <setmkvoid />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.01" y="-1" z="0.01" />
                        <size x="5.98" y="2" z="0.62" />
                    </drawbox>
                    <setmkbound mk="1" />
                    <drawbox>
                        <boxfill>solid</boxfill>
                        <point x="0.25" y="-1" z="0.01" />
                        <size x="0.03" y="2" z="0.4" />
                    </drawbox>
                    <setmkfluid mk="0" />
                    <fillbox x="3" y="0" z="0.1">
                        <modefill>void</modefill>
                        <point x="0" y="-1" z="0" />
                        <size x="6" y="2" z="0.276" />
                    </fillbox>
                </mainlist>
            </commands>
        </geometry>
        <motion>
            <objreal ref="1">
                <begin mov="1" start="0" />
                <mvnull id="1" />
            </objreal>
        </motion>
    </casedef>
    <execution>
        <special>
            <wavepaddles>
                <flap>
                    <mkbound value="1" comment="Mk-Bound of the flap particles" />
                    <start value="0" />
                    <duration value="0" comment="0: to the end of the run" />
                    <depth value="0.27" />
                    <variabledraft value="0" comment="Hinge on the bed" />
                    <flapaxis0 x="0.265" y="0" z="0.005" comment="Hinge axis: the flap's foot on the bed face" />
                    <flapaxis1 x="0.265" y="1" z="0.005" />
                    <waveorder value="1" />
                    <waveheight value="0.08" />
                    <waveperiod value="1.3" />
                    <gainstroke value="1" />
                    <phase value="0" />
                    <ramp value="2" comment="Periods of ramp" />
                    <savemotion xpos="1.0" zpos="-0.1" comment="WavePaddle_mkb0001.csv: theory 1 m in front of the flap" />
                </flap>
            </wavepaddles>
            <gauges>
                <swl name="OneL">
                    <computedt value="0.01" />
                    <output value="true" />
                    <outputdt value="0.01" />
                    <pointdp coefdp="0.5" />
                    <point0 x="2.16" y="0" z="0.05" />
                    <point2 x="2.16" y="0" z="0.5" />
                </swl>
                <swl name="TwoL">
                    <computedt value="0.01" />
                    <output value="true" />
                    <outputdt value="0.01" />
                    <pointdp coefdp="0.5" />
                    <point0 x="4.04" y="0" z="0.05" />
                    <point2 x="4.04" y="0" z="0.5" />
                </swl>
            </gauges>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="1" />
            <parameter key="Visco" value="0.01" />
            <parameter key="ViscoBoundFactor" value="1" />
            <parameter key="DensityDT" value="1" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="CoefDtMin" value="0.05" />
            <parameter key="TimeMax" value="12" />
            <parameter key="TimeOut" value="0.1" />
            <parameter key="RhopOutMin" value="700" />
            <parameter key="RhopOutMax" value="1300" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 50%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
