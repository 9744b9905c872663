<?xml version="1.0" encoding="UTF-8" ?>
<!-- The damping flume with mDBC walls (surfzone example, DualSPHysics XML): 6 m of still water
     0.27 m deep, H = 0.1 m, T = 1.3 s (L = 1.877 m) from a piston with AWAS, a damping zone over
     the last 2 m, three SWL gauges around 1 L from the paddle, as damping_flume.xml; here the
     walls are mDBC (Boundary 2, wall normals computed from the geometry) with DualSPHysics 5.4's
     mDBC2 density rule (SlipMode 3) and its no-penetration correction (NoPenetration 1), no
     viscosity between fluid and walls (ViscoBoundFactor 0), water's laminar viscosity and
     coefh 1.2: the physics that keeps the wave's height over 5 wavelengths (surfzone validate
     waves_decay, full form: +0.6 %) and loses no fluid over 20 peak periods of an irregular sea
     (waves_irregular; docs/scenes.md, docs/waves.md):
       surfzone run examples/scenes/mdbc_flume.xml
     dp = 0.01 m (H/dp = 10), Molteni density diffusion. -->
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
            <coefh value="1.2" />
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
                        <point x="0.05" y="-1" z="0.01" />
                        <size x="0.03" y="2" z="0.5" />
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
                <piston>
                    <mkbound value="1" comment="Mk-Bound of the piston particles" />
                    <start value="0" />
                    <duration value="0" comment="0: to the end of the run" />
                    <depth value="0.27" />
                    <pistondir x="1" y="0" z="0" />
                    <waveorder value="1" />
                    <waveheight value="0.1" />
                    <waveperiod value="1.3" />
                    <gainstroke value="1" />
                    <phase value="0" />
                    <ramp value="2" comment="Periods of ramp" />
                    <awas_zsurf>
                        <swl value="0.275" comment="Still water level z: the top fluid layer (0.27) plus dp/2" />
                        <gaugex valuedp="5" comment="5 dp in front of the paddle" />
                        <gaugezmin value="0.05" />
                        <gaugezmax value="0.5" />
                        <gaugedp value="0.25" />
                        <limitace value="2" />
                        <savedata value="1" comment="Writes AWAS_mkbound1.csv" />
                    </awas_zsurf>
                </piston>
            </wavepaddles>
            <damping>
                <dampingzone>
                    <limitmin x="4.0" y="0" z="0" comment="Damping starts here" />
                    <limitmax x="6.0" y="0" z="0" comment="Full damping from here on" />
                    <overlimit value="1" />
                    <redumax value="10" />
                    <factorxyz x="1" y="1" z="1" />
                </dampingzone>
            </damping>
            <gauges>
                <swl name="R0">
                    <computedt value="0.01" />
                    <output value="true" />
                    <outputdt value="0.01" />
                    <pointdp coefdp="0.5" />
                    <point0 x="1.96" y="0" z="0.05" />
                    <point2 x="1.96" y="0" z="0.5" />
                </swl>
<swl name="R1">
                    <computedt value="0.01" />
                    <output value="true" />
                    <outputdt value="0.01" />
                    <pointdp coefdp="0.5" />
                    <point0 x="2.15" y="0" z="0.05" />
                    <point2 x="2.15" y="0" z="0.5" />
                </swl>
<swl name="R2">
                    <computedt value="0.01" />
                    <output value="true" />
                    <outputdt value="0.01" />
                    <pointdp coefdp="0.5" />
                    <point0 x="2.43" y="0" z="0.05" />
                    <point2 x="2.43" y="0" z="0.5" />
                </swl>
            </gauges>
        </special>
        <parameters>
            <parameter key="Boundary" value="2" comment="Boundary method 1:DBC, 2:mDBC (default=1)" />
            <parameter key="SlipMode" value="3" comment="mDBC rule 1:English et al., 2:mDBC2 no-slip, 3:mDBC2 free slip (default=1)" />
            <parameter key="NoPenetration" value="1" comment="mDBC2 no-penetration correction 0:Off, 1:On (default=0)" />
            <parameter key="StepAlgorithm" value="2" />
            <parameter key="Kernel" value="2" />
            <parameter key="ViscoTreatment" value="3" comment="3: laminar, Visco is the kinematic viscosity" />
            <parameter key="Visco" value="1e-6" />
            <parameter key="ViscoBoundFactor" value="0" />
            <parameter key="DensityDT" value="1" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="CoefDtMin" value="0.05" />
            <parameter key="TimeMax" value="20" />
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
