<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-18T18:32:16.739667+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="plain.nod.xml"/>
        <edge-files value="plain.edg.xml"/>
        <connection-files value="plain.con.xml"/>
    </input>

    <output>
        <output-file value="net.net.xml"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,-240.00,1400.00,0.00" origBoundary="0.00,-240.00,1400.00,0.00" projParameter="!"/>

    <edge id=":j1_0" function="internal">
        <lane id=":j1_0_0" index="0" speed="16.67" length="11.20" shape="157.20,1.60 146.00,1.60"/>
    </edge>
    <edge id=":j1_1" function="internal">
        <lane id=":j1_1_0" index="0" speed="6.51" length="9.03" shape="151.60,-10.40 151.95,-7.95 153.00,-6.20 154.75,-5.15 157.20,-4.80"/>
    </edge>
    <edge id=":j1_2" function="internal">
        <lane id=":j1_2_0" index="0" speed="8.10" length="14.57" shape="151.60,-10.40 151.25,-5.15 150.20,-1.40 148.45,0.85 146.00,1.60"/>
    </edge>
    <edge id=":j1_3" function="internal">
        <lane id=":j1_3_0" index="0" speed="16.67" length="11.20" shape="146.00,-4.80 157.20,-4.80"/>
        <lane id=":j1_3_1" index="1" speed="16.67" length="11.20" shape="146.00,-1.60 157.20,-1.60"/>
    </edge>
    <edge id=":j2_0" function="internal">
        <lane id=":j2_0_0" index="0" speed="16.67" length="11.20" shape="307.20,1.60 296.00,1.60"/>
    </edge>
    <edge id=":j2_1" function="internal">
        <lane id=":j2_1_0" index="0" speed="6.51" length="9.03" shape="301.60,-10.40 301.95,-7.95 303.00,-6.20 304.75,-5.15 307.20,-4.80"/>
    </edge>
    <edge id=":j2_2" function="internal">
        <lane id=":j2_2_0" index="0" speed="8.10" length="14.57" shape="301.60,-10.40 301.25,-5.15 300.20,-1.40 298.45,0.85 296.00,1.60"/>
    </edge>
    <edge id=":j2_3" function="internal">
        <lane id=":j2_3_0" index="0" speed="16.67" length="11.20" shape="296.00,-4.80 307.20,-4.80"/>
        <lane id=":j2_3_1" index="1" speed="16.67" length="11.20" shape="296.00,-1.60 307.20,-1.60"/>
    </edge>
    <edge id=":j3_0" function="internal">
        <lane id=":j3_0_0" index="0" speed="16.67" length="11.20" shape="457.20,1.60 446.00,1.60"/>
    </edge>
    <edge id=":j3_1" function="internal">
        <lane id=":j3_1_0" index="0" speed="6.51" length="9.03" shape="451.60,-10.40 451.95,-7.95 453.00,-6.20 454.75,-5.15 457.20,-4.80"/>
    </edge>
    <edge id=":j3_2" function="internal">
        <lane id=":j3_2_0" index="0" speed="8.10" length="14.57" shape="451.60,-10.40 451.25,-5.15 450.20,-1.40 448.45,0.85 446.00,1.60"/>
    </edge>
    <edge id=":j3_3" function="internal">
        <lane id=":j3_3_0" index="0" speed="16.67" length="11.20" shape="446.00,-4.80 457.20,-4.80"/>
        <lane id=":j3_3_1" index="1" speed="16.67" length="11.20" shape="446.00,-1.60 457.20,-1.60"/>
    </edge>
    <edge id=":j4_0" function="internal">
        <lane id=":j4_0_0" index="0" speed="16.67" length="11.20" shape="607.20,1.60 596.00,1.60"/>
    </edge>
    <edge id=":j4_1" function="internal">
        <lane id=":j4_1_0" index="0" speed="6.51" length="9.03" shape="601.60,-10.40 601.95,-7.95 603.00,-6.20 604.75,-5.15 607.20,-4.80"/>
    </edge>
    <edge id=":j4_2" function="internal">
        <lane id=":j4_2_0" index="0" speed="8.10" length="14.57" shape="601.60,-10.40 601.25,-5.15 600.20,-1.40 598.45,0.85 596.00,1.60"/>
    </edge>
    <edge id=":j4_3" function="internal">
        <lane id=":j4_3_0" index="0" speed="16.67" length="11.20" shape="596.00,-4.80 607.20,-4.80"/>
        <lane id=":j4_3_1" index="1" speed="16.67" length="11.20" shape="596.00,-1.60 607.20,-1.60"/>
    </edge>
    <edge id=":j5_0" function="internal">
        <lane id=":j5_0_0" index="0" speed="16.67" length="11.20" shape="757.20,1.60 746.00,1.60"/>
    </edge>
    <edge id=":j5_1" function="internal">
        <lane id=":j5_1_0" index="0" speed="6.51" length="9.03" shape="751.60,-10.40 751.95,-7.95 753.00,-6.20 754.75,-5.15 757.20,-4.80"/>
    </edge>
    <edge id=":j5_2" function="internal">
        <lane id=":j5_2_0" index="0" speed="8.10" length="14.57" shape="751.60,-10.40 751.25,-5.15 750.20,-1.40 748.45,0.85 746.00,1.60"/>
    </edge>
    <edge id=":j5_3" function="internal">
        <lane id=":j5_3_0" index="0" speed="16.67" length="11.20" shape="746.00,-4.80 757.20,-4.80"/>
        <lane id=":j5_3_1" index="1" speed="16.67" length="11.20" shape="746.00,-1.60 757.20,-1.60"/>
    </edge>
    <edge id=":j6_0" function="internal">
        <lane id=":j6_0_0" index="0" speed="16.67" length="11.20" shape="907.20,1.60 896.00,1.60"/>
    </edge>
    <edge id=":j6_1" function="internal">
        <lane id=":j6_1_0" index="0" speed="6.51" length="9.03" shape="901.60,-10.40 901.95,-7.95 903.00,-6.20 904.75,-5.15 907.20,-4.80"/>
    </edge>
    <edge id=":j6_2" function="internal">
        <lane id=":j6_2_0" index="0" speed="8.10" length="14.57" shape="901.60,-10.40 901.25,-5.15 900.20,-1.40 898.45,0.85 896.00,1.60"/>
    </edge>
    <edge id=":j6_3" function="internal">
        <lane id=":j6_3_0" index="0" speed="16.67" length="11.20" shape="896.00,-4.80 907.20,-4.80"/>
        <lane id=":j6_3_1" index="1" speed="16.67" length="11.20" shape="896.00,-1.60 907.20,-1.60"/>
    </edge>

    <edge id="main_0" from="west" to="j1" priority="3">
        <lane id="main_0_0" index="0" speed="16.67" length="146.00" shape="0.00,-4.80 146.00,-4.80"/>
        <lane id="main_0_1" index="1" speed="16.67" length="146.00" shape="0.00,-1.60 146.00,-1.60"/>
    </edge>
    <edge id="main_1" from="j1" to="j2" priority="3">
        <lane id="main_1_0" index="0" speed="16.67" length="138.80" shape="157.20,-4.80 296.00,-4.80"/>
        <lane id="main_1_1" index="1" speed="16.67" length="138.80" shape="157.20,-1.60 296.00,-1.60"/>
    </edge>
    <edge id="main_2" from="j2" to="j3" priority="3">
        <lane id="main_2_0" index="0" speed="16.67" length="138.80" shape="307.20,-4.80 446.00,-4.80"/>
        <lane id="main_2_1" index="1" speed="16.67" length="138.80" shape="307.20,-1.60 446.00,-1.60"/>
    </edge>
    <edge id="main_3" from="j3" to="j4" priority="3">
        <lane id="main_3_0" index="0" speed="16.67" length="138.80" shape="457.20,-4.80 596.00,-4.80"/>
        <lane id="main_3_1" index="1" speed="16.67" length="138.80" shape="457.20,-1.60 596.00,-1.60"/>
    </edge>
    <edge id="main_4" from="j4" to="j5" priority="3">
        <lane id="main_4_0" index="0" speed="16.67" length="138.80" shape="607.20,-4.80 746.00,-4.80"/>
        <lane id="main_4_1" index="1" speed="16.67" length="138.80" shape="607.20,-1.60 746.00,-1.60"/>
    </edge>
    <edge id="main_5" from="j5" to="j6" priority="3">
        <lane id="main_5_0" index="0" speed="16.67" length="138.80" shape="757.20,-4.80 896.00,-4.80"/>
        <lane id="main_5_1" index="1" speed="16.67" length="138.80" shape="757.20,-1.60 896.00,-1.60"/>
    </edge>
    <edge id="main_6" from="j6" to="east" priority="3">
        <lane id="main_6_0" index="0" speed="16.67" length="492.80" shape="907.20,-4.80 1400.00,-4.80"/>
        <lane id="main_6_1" index="1" speed="16.67" length="492.80" shape="907.20,-1.60 1400.00,-1.60"/>
    </edge>
    <edge id="opp_0" from="j1" to="west" priority="3">
        <lane id="opp_0_0" index="0" speed="16.67" length="146.00" shape="146.00,1.60 0.00,1.60"/>
    </edge>
    <edge id="opp_1" from="j2" to="j1" priority="3">
        <lane id="opp_1_0" index="0" speed="16.67" length="138.80" shape="296.00,1.60 157.20,1.60"/>
    </edge>
    <edge id="opp_2" from="j3" to="j2" priority="3">
        <lane id="opp_2_0" index="0" speed="16.67" length="138.80" shape="446.00,1.60 307.20,1.60"/>
    </edge>
    <edge id="opp_3" from="j4" to="j3" priority="3">
        <lane id="opp_3_0" index="0" speed="16.67" length="138.80" shape="596.00,1.60 457.20,1.60"/>
    </edge>
    <edge id="opp_4" from="j5" to="j4" priority="3">
        <lane id="opp_4_0" index="0" speed="16.67" length="138.80" shape="746.00,1.60 607.20,1.60"/>
    </edge>
    <edge id="opp_5" from="j6" to="j5" priority="3">
        <lane id="opp_5_0" index="0" speed="16.67" length="138.80" shape="896.00,1.60 757.20,1.60"/>
    </edge>
    <edge id="opp_6" from="east" to="j6" priority="3">
        <lane id="opp_6_0" index="0" speed="16.67" length="492.80" shape="1400.00,1.60 907.20,1.60"/>
    </edge>
    <edge id="side1_in" from="south1" to="j1" priority="1">
        <lane id="side1_in_0" index="0" speed="13.89" length="229.60" shape="151.60,-240.00 151.60,-10.40"/>
    </edge>
    <edge id="side2_in" from="south2" to="j2" priority="1">
        <lane id="side2_in_0" index="0" speed="13.89" length="229.60" shape="301.60,-240.00 301.60,-10.40"/>
    </edge>
    <edge id="side3_in" from="south3" to="j3" priority="1">
        <lane id="side3_in_0" index="0" speed="13.89" length="229.60" shape="451.60,-240.00 451.60,-10.40"/>
    </edge>
    <edge id="side4_in" from="south4" to="j4" priority="1">
        <lane id="side4_in_0" index="0" speed="13.89" length="229.60" shape="601.60,-240.00 601.60,-10.40"/>
    </edge>
    <edge id="side5_in" from="south5" to="j5" priority="1">
        <lane id="side5_in_0" index="0" speed="13.89" length="229.60" shape="751.60,-240.00 751.60,-10.40"/>
    </edge>
    <edge id="side6_in" from="south6" to="j6" priority="1">
        <lane id="side6_in_0" index="0" speed="13.89" length="229.60" shape="901.60,-240.00 901.60,-10.40"/>
    </edge>

    <junction id="east" type="dead_end" x="1400.00" y="0.00" incLanes="main_6_0 main_6_1" intLanes="" shape="1400.00,0.00 1400.00,-6.40 1400.00,0.00"/>
    <junction id="j1" type="priority" x="150.00" y="0.00" incLanes="opp_1_0 side1_in_0 main_0_0 main_0_1" intLanes=":j1_0_0 :j1_1_0 :j1_2_0 :j1_3_0 :j1_3_1" shape="157.20,3.20 157.20,-6.40 154.98,-6.84 154.20,-7.40 153.64,-8.18 153.31,-9.18 153.20,-10.40 150.00,-10.40 149.56,-8.18 149.00,-7.40 148.22,-6.84 147.22,-6.51 146.00,-6.40 146.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="j2" type="priority" x="300.00" y="0.00" incLanes="opp_2_0 side2_in_0 main_1_0 main_1_1" intLanes=":j2_0_0 :j2_1_0 :j2_2_0 :j2_3_0 :j2_3_1" shape="307.20,3.20 307.20,-6.40 304.98,-6.84 304.20,-7.40 303.64,-8.18 303.31,-9.18 303.20,-10.40 300.00,-10.40 299.56,-8.18 299.00,-7.40 298.22,-6.84 297.22,-6.51 296.00,-6.40 296.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="j3" type="priority" x="450.00" y="0.00" incLanes="opp_3_0 side3_in_0 main_2_0 main_2_1" intLanes=":j3_0_0 :j3_1_0 :j3_2_0 :j3_3_0 :j3_3_1" shape="457.20,3.20 457.20,-6.40 454.98,-6.84 454.20,-7.40 453.64,-8.18 453.31,-9.18 453.20,-10.40 450.00,-10.40 449.56,-8.18 449.00,-7.40 448.22,-6.84 447.22,-6.51 446.00,-6.40 446.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="j4" type="priority" x="600.00" y="0.00" incLanes="opp_4_0 side4_in_0 main_3_0 main_3_1" intLanes=":j4_0_0 :j4_1_0 :j4_2_0 :j4_3_0 :j4_3_1" shape="607.20,3.20 607.20,-6.40 604.98,-6.84 604.20,-7.40 603.64,-8.18 603.31,-9.18 603.20,-10.40 600.00,-10.40 599.56,-8.18 599.00,-7.40 598.22,-6.84 597.22,-6.51 596.00,-6.40 596.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="j5" type="priority" x="750.00" y="0.00" incLanes="opp_5_0 side5_in_0 main_4_0 main_4_1" intLanes=":j5_0_0 :j5_1_0 :j5_2_0 :j5_3_0 :j5_3_1" shape="757.20,3.20 757.20,-6.40 754.98,-6.84 754.20,-7.40 753.64,-8.18 753.31,-9.18 753.20,-10.40 750.00,-10.40 749.56,-8.18 749.00,-7.40 748.22,-6.84 747.22,-6.51 746.00,-6.40 746.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="j6" type="priority" x="900.00" y="0.00" incLanes="opp_6_0 side6_in_0 main_5_0 main_5_1" intLanes=":j6_0_0 :j6_1_0 :j6_2_0 :j6_3_0 :j6_3_1" shape="907.20,3.20 907.20,-6.40 904.98,-6.84 904.20,-7.40 903.64,-8.18 903.31,-9.18 903.20,-10.40 900.00,-10.40 899.56,-8.18 899.00,-7.40 898.22,-6.84 897.22,-6.51 896.00,-6.40 896.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="south1" type="dead_end" x="150.00" y="-240.00" incLanes="" intLanes="" shape="150.00,-240.00 153.20,-240.00"/>
    <junction id="south2" type="dead_end" x="300.00" y="-240.00" incLanes="" intLanes="" shape="300.00,-240.00 303.20,-240.00"/>
    <junction id="south3" type="dead_end" x="450.00" y="-240.00" incLanes="" intLanes="" shape="450.00,-240.00 453.20,-240.00"/>
    <junction id="south4" type="dead_end" x="600.00" y="-240.00" incLanes="" intLanes="" shape="600.00,-240.00 603.20,-240.00"/>
    <junction id="south5" type="dead_end" x="750.00" y="-240.00" incLanes="" intLanes="" shape="750.00,-240.00 753.20,-240.00"/>
    <junction id="south6" type="dead_end" x="900.00" y="-240.00" incLanes="" intLanes="" shape="900.00,-240.00 903.20,-240.00"/>
    <junction id="west" type="dead_end" x="0.00" y="0.00" incLanes="opp_0_0" intLanes="" shape="0.00,0.00 0.00,3.20 0.00,0.00"/>

    <connection from="main_0" to="main_1" fromLane="0" toLane="0" via=":j1_3_0" dir="s" state="M"/>
    <connection from="main_0" to="main_1" fromLane="1" toLane="1" via=":j1_3_1" dir="s" state="M"/>
    <connection from="main_1" to="main_2" fromLane="0" toLane="0" via=":j2_3_0" dir="s" state="M"/>
    <connection from="main_1" to="main_2" fromLane="1" toLane="1" via=":j2_3_1" dir="s" state="M"/>
    <connection from="main_2" to="main_3" fromLane="0" toLane="0" via=":j3_3_0" dir="s" state="M"/>
    <connection from="main_2" to="main_3" fromLane="1" toLane="1" via=":j3_3_1" dir="s" state="M"/>
    <connection from="main_3" to="main_4" fromLane="0" toLane="0" via=":j4_3_0" dir="s" state="M"/>
    <connection from="main_3" to="main_4" fromLane="1" toLane="1" via=":j4_3_1" dir="s" state="M"/>
    <connection from="main_4" to="main_5" fromLane="0" toLane="0" via=":j5_3_0" dir="s" state="M"/>
    <connection from="main_4" to="main_5" fromLane="1" toLane="1" via=":j5_3_1" dir="s" state="M"/>
    <connection from="main_5" to="main_6" fromLane="0" toLane="0" via=":j6_3_0" dir="s" state="M"/>
    <connection from="main_5" to="main_6" fromLane="1" toLane="1" via=":j6_3_1" dir="s" state="M"/>
    <connection from="opp_1" to="opp_0" fromLane="0" toLane="0" via=":j1_0_0" dir="s" state="M"/>
    <connection from="opp_2" to="opp_1" fromLane="0" toLane="0" via=":j2_0_0" dir="s" state="M"/>
    <connection from="opp_3" to="opp_2" fromLane="0" toLane="0" via=":j3_0_0" dir="s" state="M"/>
    <connection from="opp_4" to="opp_3" fromLane="0" toLane="0" via=":j4_0_0" dir="s" state="M"/>
    <connection from="opp_5" to="opp_4" fromLane="0" toLane="0" via=":j5_0_0" dir="s" state="M"/>
    <connection from="opp_6" to="opp_5" fromLane="0" toLane="0" via=":j6_0_0" dir="s" state="M"/>
    <connection from="side1_in" to="main_1" fromLane="0" toLane="0" via=":j1_1_0" dir="r" state="m"/>
    <connection from="side1_in" to="opp_0" fromLane="0" toLane="0" via=":j1_2_0" dir="l" state="m"/>
    <connection from="side2_in" to="main_2" fromLane="0" toLane="0" via=":j2_1_0" dir="r" state="m"/>
    <connection from="side2_in" to="opp_1" fromLane="0" toLane="0" via=":j2_2_0" dir="l" state="m"/>
    <connection from="side3_in" to="main_3" fromLane="0" toLane="0" via=":j3_1_0" dir="r" state="m"/>
    <connection from="side3_in" to="opp_2" fromLane="0" toLane="0" via=":j3_2_0" dir="l" state="m"/>
    <connection from="side4_in" to="main_4" fromLane="0" toLane="0" via=":j4_1_0" dir="r" state="m"/>
    <connection from="side4_in" to="opp_3" fromLane="0" toLane="0" via=":j4_2_0" dir="l" state="m"/>
    <connection from="side5_in" to="main_5" fromLane="0" toLane="0" via=":j5_1_0" dir="r" state="m"/>
    <connection from="side5_in" to="opp_4" fromLane="0" toLane="0" via=":j5_2_0" dir="l" state="m"/>
    <connection from="side6_in" to="main_6" fromLane="0" toLane="0" via=":j6_1_0" dir="r" state="m"/>
    <connection from="side6_in" to="opp_5" fromLane="0" toLane="0" via=":j6_2_0" dir="l" state="m"/>

    <connection from=":j1_0" to="opp_0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j1_1" to="main_1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j1_2" to="opp_0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j1_3" to="main_1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j1_3" to="main_1" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":j2_0" to="opp_1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j2_1" to="main_2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j2_2" to="opp_1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j2_3" to="main_2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j2_3" to="main_2" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":j3_0" to="opp_2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j3_1" to="main_3" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j3_2" to="opp_2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j3_3" to="main_3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j3_3" to="main_3" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":j4_0" to="opp_3" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j4_1" to="main_4" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j4_2" to="opp_3" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j4_3" to="main_4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j4_3" to="main_4" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":j5_0" to="opp_4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j5_1" to="main_5" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j5_2" to="opp_4" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j5_3" to="main_5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j5_3" to="main_5" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":j6_0" to="opp_5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j6_1" to="main_6" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j6_2" to="opp_5" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j6_3" to="main_6" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j6_3" to="main_6" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
