<?xml version="1.0" encoding="UTF-8" ?>
<!-- An irregular-wave flume (surfzone example, DualSPHysics XML): a JONSWAP sea, Hs = 0.06 m,
     Tp = 1.3 s, gamma 3.3, 50 components (stretched bins, seed 7, starting at a zero crossing)
     from a piston with AWAS in 0.27 m of water, a damping zone over the last 2 m. The paddle's
     motion and the target elevation without running SPH:
       surfzone waves series examples/scenes/jonswap_awas_flume.xml
     then run it and compare the gauges:
       surfzone run examples/scenes/jonswap_awas_flume.xml
     dp = 0.01 m (Hs/dp = 6). The walls and viscosity are those of surfzone validate
     waves_irregular, which keeps Hm0 within 3.5 % of the components' linear series at 0.5 Lp
     with no fluid lost (docs/waves.md): mDBC with the mDBC2 density rule (Boundary 2,
     SlipMode 3) and its no-penetration correction (NoPenetration 1), no fluid-wall viscosity
     (ViscoBoundFactor 0), water's laminar viscosity, coefh 1.2. -->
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
                <piston_spectrum>
                    <mkbound value="1" comment="Mk-Bound of the piston particles" />
                    <start value="0" />
                    <duration value="0" comment="0: to the end of the run" />
                    <depth value="0.27" />
                    <pistondir x="1" y="0" z="0" />
                    <spectrum value="jonswap" />
                    <discretization value="stretched" />
                    <waveorder value="1" />
                    <waveheight value="0.06" comment="Hs" />
                    <waveperiod value="1.3" comment="Tp" />
                    <gainstroke value="1" />
                    <peakcoef value="3.3" />
                    <waves value="50" />
                    <randomseed value="7" />
                    <serieini value="0" autofit="true" />
                    <ramptime value="2.6" />
                    <awas_zsurf>
                        <swl value="0.275" comment="Still water level z: the top fluid layer (0.27) plus dp/2" />
                        <gaugex valuedp="5" comment="5 dp in front of the paddle" />
                        <gaugezmin value="0.05" />
                        <gaugezmax value="0.5" />
                        <gaugedp value="0.25" />
                        <limitace value="2" />
                        <savedata value="1" comment="Writes AWAS_mkbound1.csv" />
                    </awas_zsurf>
                </piston_spectrum>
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
            <parameter key="TimeMax" value="40" />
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
