<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T20:34:28.920267+00:00 by Eclipse SUMO netconvert 1.28.0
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

    <location netOffset="0.00,0.00" convBoundary="0.00,-240.00,1250.00,0.00" origBoundary="0.00,-240.00,1250.00,0.00" projParameter="!"/>

    <edge id=":j1_0" function="internal">
        <lane id=":j1_0_0" index="0" speed="16.67" length="11.20" shape="457.20,1.60 446.00,1.60"/>
    </edge>
    <edge id=":j1_1" function="internal">
        <lane id=":j1_1_0" index="0" speed="6.51" length="9.03" shape="451.60,-10.40 451.95,-7.95 453.00,-6.20 454.75,-5.15 457.20,-4.80"/>
    </edge>
    <edge id=":j1_2" function="internal">
        <lane id=":j1_2_0" index="0" speed="8.10" length="14.57" shape="451.60,-10.40 451.25,-5.15 450.20,-1.40 448.45,0.85 446.00,1.60"/>
    </edge>
    <edge id=":j1_3" function="internal">
        <lane id=":j1_3_0" index="0" speed="16.67" length="11.20" shape="446.00,-4.80 457.20,-4.80"/>
        <lane id=":j1_3_1" index="1" speed="16.67" length="11.20" shape="446.00,-1.60 457.20,-1.60"/>
    </edge>
    <edge id=":j2_0" function="internal">
        <lane id=":j2_0_0" index="0" speed="16.67" length="11.20" shape="857.20,1.60 846.00,1.60"/>
    </edge>
    <edge id=":j2_1" function="internal">
        <lane id=":j2_1_0" index="0" speed="6.51" length="9.03" shape="851.60,-10.40 851.95,-7.95 853.00,-6.20 854.75,-5.15 857.20,-4.80"/>
    </edge>
    <edge id=":j2_2" function="internal">
        <lane id=":j2_2_0" index="0" speed="8.10" length="14.57" shape="851.60,-10.40 851.25,-5.15 850.20,-1.40 848.45,0.85 846.00,1.60"/>
    </edge>
    <edge id=":j2_3" function="internal">
        <lane id=":j2_3_0" index="0" speed="16.67" length="11.20" shape="846.00,-4.80 857.20,-4.80"/>
        <lane id=":j2_3_1" index="1" speed="16.67" length="11.20" shape="846.00,-1.60 857.20,-1.60"/>
    </edge>

    <edge id="main_e" from="j2" to="east" priority="3">
        <lane id="main_e_0" index="0" speed="16.67" length="392.80" shape="857.20,-4.80 1250.00,-4.80"/>
        <lane id="main_e_1" index="1" speed="16.67" length="392.80" shape="857.20,-1.60 1250.00,-1.60"/>
    </edge>
    <edge id="main_m" from="j1" to="j2" priority="3">
        <lane id="main_m_0" index="0" speed="16.67" length="388.80" shape="457.20,-4.80 846.00,-4.80"/>
        <lane id="main_m_1" index="1" speed="16.67" length="388.80" shape="457.20,-1.60 846.00,-1.60"/>
    </edge>
    <edge id="main_w" from="west" to="j1" priority="3">
        <lane id="main_w_0" index="0" speed="16.67" length="446.00" shape="0.00,-4.80 446.00,-4.80"/>
        <lane id="main_w_1" index="1" speed="16.67" length="446.00" shape="0.00,-1.60 446.00,-1.60"/>
    </edge>
    <edge id="opp_in" from="east" to="j2" priority="3">
        <lane id="opp_in_0" index="0" speed="16.67" length="392.80" shape="1250.00,1.60 857.20,1.60"/>
    </edge>
    <edge id="opp_m" from="j2" to="j1" priority="3">
        <lane id="opp_m_0" index="0" speed="16.67" length="388.80" shape="846.00,1.60 457.20,1.60"/>
    </edge>
    <edge id="opp_out" from="j1" to="west" priority="3">
        <lane id="opp_out_0" index="0" speed="16.67" length="446.00" shape="446.00,1.60 0.00,1.60"/>
    </edge>
    <edge id="side1_in" from="south1" to="j1" priority="1">
        <lane id="side1_in_0" index="0" speed="13.89" length="229.60" shape="451.60,-240.00 451.60,-10.40"/>
    </edge>
    <edge id="side2_in" from="south2" to="j2" priority="1">
        <lane id="side2_in_0" index="0" speed="13.89" length="229.60" shape="851.60,-240.00 851.60,-10.40"/>
    </edge>

    <junction id="east" type="dead_end" x="1250.00" y="0.00" incLanes="main_e_0 main_e_1" intLanes="" shape="1250.00,0.00 1250.00,-6.40 1250.00,0.00"/>
    <junction id="j1" type="priority" x="450.00" y="0.00" incLanes="opp_m_0 side1_in_0 main_w_0 main_w_1" intLanes=":j1_0_0 :j1_1_0 :j1_2_0 :j1_3_0 :j1_3_1" shape="457.20,3.20 457.20,-6.40 454.98,-6.84 454.20,-7.40 453.64,-8.18 453.31,-9.18 453.20,-10.40 450.00,-10.40 449.56,-8.18 449.00,-7.40 448.22,-6.84 447.22,-6.51 446.00,-6.40 446.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="j2" type="priority" x="850.00" y="0.00" incLanes="opp_in_0 side2_in_0 main_m_0 main_m_1" intLanes=":j2_0_0 :j2_1_0 :j2_2_0 :j2_3_0 :j2_3_1" shape="857.20,3.20 857.20,-6.40 854.98,-6.84 854.20,-7.40 853.64,-8.18 853.31,-9.18 853.20,-10.40 850.00,-10.40 849.56,-8.18 849.00,-7.40 848.22,-6.84 847.22,-6.51 846.00,-6.40 846.00,3.20">
        <request index="0" response="00000" foes="00100" cont="0"/>
        <request index="1" response="11000" foes="11000" cont="0"/>
        <request index="2" response="11001" foes="11001" cont="0"/>
        <request index="3" response="00000" foes="00110" cont="0"/>
        <request index="4" response="00000" foes="00110" cont="0"/>
    </junction>
    <junction id="south1" type="dead_end" x="450.00" y="-240.00" incLanes="" intLanes="" shape="450.00,-240.00 453.20,-240.00"/>
    <junction id="south2" type="dead_end" x="850.00" y="-240.00" incLanes="" intLanes="" shape="850.00,-240.00 853.20,-240.00"/>
    <junction id="west" type="dead_end" x="0.00" y="0.00" incLanes="opp_out_0" intLanes="" shape="0.00,0.00 0.00,3.20 0.00,0.00"/>

    <connection from="main_m" to="main_e" fromLane="0" toLane="0" via=":j2_3_0" dir="s" state="M"/>
    <connection from="main_m" to="main_e" fromLane="1" toLane="1" via=":j2_3_1" dir="s" state="M"/>
    <connection from="main_w" to="main_m" fromLane="0" toLane="0" via=":j1_3_0" dir="s" state="M"/>
    <connection from="main_w" to="main_m" fromLane="1" toLane="1" via=":j1_3_1" dir="s" state="M"/>
    <connection from="opp_in" to="opp_m" fromLane="0" toLane="0" via=":j2_0_0" dir="s" state="M"/>
    <connection from="opp_m" to="opp_out" fromLane="0" toLane="0" via=":j1_0_0" dir="s" state="M"/>
    <connection from="side1_in" to="main_m" fromLane="0" toLane="0" via=":j1_1_0" dir="r" state="m"/>
    <connection from="side1_in" to="opp_out" fromLane="0" toLane="0" via=":j1_2_0" dir="l" state="m"/>
    <connection from="side2_in" to="main_e" fromLane="0" toLane="0" via=":j2_1_0" dir="r" state="m"/>
    <connection from="side2_in" to="opp_m" fromLane="0" toLane="0" via=":j2_2_0" dir="l" state="m"/>

    <connection from=":j1_0" to="opp_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j1_1" to="main_m" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j1_2" to="opp_out" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j1_3" to="main_m" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j1_3" to="main_m" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":j2_0" to="opp_m" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j2_1" to="main_e" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":j2_2" to="opp_m" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":j2_3" to="main_e" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":j2_3" to="main_e" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
