<?xml version="1.0" encoding="UTF-8" ?>
<!-- surfzone example: an SPH box driven by a wave model through a coupled inlet.

     Waves (the wave model's Airy wave, H 0.05 m, T 1.3 s, L 1.96 m) on d = 0.3 m of water enter
     a 2D box through the inlet at x = 0, whose velocity and surface come from a coupling peer
     (<imposevelocity mode="coupled">, <imposezsurf mode="coupled">). The box ends at a wall at x = 1.98 m (1 L): the wave reflects, and the peer
     sees the reflection through SPH's feedback (two-way).

     A coupled scene runs only as a session of `surfzone serve`: `surfzone run` refuses it
     (it has no peer). To run it:
         surfzone serve --data srv &
         surfzone-oceanwave --scene examples/scenes/coupled_wall.xml --periods 8 --out ow
     `surfzone check` prints the grid the coupled zone expects from its peer (docs/coupling.md).
     dp 0.02 m (H/dp 2.5) is the coarsest that carries this wave; halve it for figures. -->
<case>
    <casedef>
        <constantsdef>
            <gravity x="0" y="0" z="-9.81" />
            <rhop0 value="1000" />
            <hswl value="0.3" auto="false" comment="the still water depth: the sound speed's scale" />
            <gamma value="7" />
            <speedsystem value="0" auto="true" />
            <coefsound value="10" />
            <speedsound value="0" auto="true" />
            <coefh value="1.5" comment="h = 1.5 sqrt(2) dp: the open boxes' smoothing length" />
            <cflnumber value="0.2" />
        </constantsdef>
        <mkconfig boundcount="240" fluidcount="9" />
        <geometry>
            <definition dp="0.02">
                <pointmin x="-0.28" y="0" z="-0.08" />
                <pointmax x="2.24" y="0" z="0.71" />
            </definition>
            <commands>
                <mainlist>
                    <setdrawmode mode="full" />
                    <setmkbound mk="0" />
                    <drawbox comment="the bed, under the inlet's buffer, the box and the outlet's buffer">
                        <boxfill>solid</boxfill>
                        <point x="-0.24002" y="-1" z="-0.06002" />
                        <size x="2.44004" y="2" z="0.06004" />
                    </drawbox>
                    <drawbox comment="the wall at the box's far end">
                        <boxfill>solid</boxfill>
                        <point x="1.97998" y="-1" z="-0.06002" />
                        <size x="0.04004" y="2" z="0.57" />
                    </drawbox>
                    <setmkfluid mk="0" />
                    <drawbox comment="the water: lattice rows at dp .. d, the surface at d + dp/2 = 0.31 m">
                        <boxfill>solid</boxfill>
                        <point x="-0.00002" y="-1" z="0.01998" />
                        <size x="1.96004" y="2" z="0.28004" />
                    </drawbox>
                </mainlist>
            </commands>
        </geometry>
    </casedef>
    <execution>
        <special>
            <inout>
                <inoutzone comment="Inlet: the peer's velocity and surface, with the absorbing correction for what SPH sends back">
                    <refilling value="1" />
                    <inputtreatment value="1" />
                    <layers value="8" />
                    <zone2d>
                        <line>
                            <point x="-0.01" z="0.02" />
                            <point2 x="-0.01" z="0.41" />
                            <direction x="1" z="0" />
                        </line>
                    </zone2d>
                    <imposevelocity mode="coupled">
                        <coupled swl="0.31" depth="0.3" zlevels="16" comment="u, w on 16 levels from the bed to swl + d/2, across the buffer" />
                    </imposevelocity>
                    <imposerhop mode="1" />
                    <imposezsurf mode="coupled" />
                    <absorbing swl="0.31" depth="0.3" period="1.3" />
                </inoutzone>
            </inout>
            <gauges>
                <swl name="m0">
                    <computedt value="0.02" />
                    <output value="true" />
                    <outputdt value="0.02" />
                    <point0 x="0.51" y="0" z="0.02" />
                    <point2 x="0.51" y="0" z="0.41" />
                    <pointdp coefdp="0.25" />
                </swl>
                <swl name="m1">
                    <computedt value="0.02" />
                    <output value="true" />
                    <outputdt value="0.02" />
                    <point0 x="0.99" y="0" z="0.02" />
                    <point2 x="0.99" y="0" z="0.41" />
                    <pointdp coefdp="0.25" />
                </swl>
                <swl name="m2">
                    <computedt value="0.02" />
                    <output value="true" />
                    <outputdt value="0.02" />
                    <point0 x="1.49" y="0" z="0.02" />
                    <point2 x="1.49" y="0" z="0.41" />
                    <pointdp coefdp="0.25" />
                </swl>
            </gauges>
        </special>
        <parameters>
            <parameter key="StepAlgorithm" value="2" comment="Symplectic" />
            <parameter key="Kernel" value="2" comment="Wendland" />
            <parameter key="ViscoTreatment" value="3" comment="laminar" />
            <parameter key="Visco" value="1e-6" />
            <parameter key="ViscoBoundFactor" value="0" />
            <parameter key="DensityDT" value="2" comment="Fourtakas" />
            <parameter key="DensityDTvalue" value="0.1" />
            <parameter key="CoefDtMin" value="0.05" />
            <parameter key="TimeMax" value="20" comment="the session ends at the peer's end tick" />
            <parameter key="TimeOut" value="2" />
            <parameter key="RhopOutMin" value="700" />
            <parameter key="RhopOutMax" value="1300" />
            <simulationdomain>
                <posmin x="default" y="default" z="default" />
                <posmax x="default" y="default" z="default + 100%" />
            </simulationdomain>
        </parameters>
    </execution>
</case>
