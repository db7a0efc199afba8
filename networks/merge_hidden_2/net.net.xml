<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T20:34:28.253284+00:00 by Eclipse SUMO netconvert 1.28.0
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

    <location netOffset="0.00,0.00" convBoundary="0.00,-60.00,1250.00,0.00" origBoundary="0.00,-60.00,1250.00,0.00" projParameter="!"/>

    <edge id=":merge_begin_0" function="internal">
        <lane id=":merge_begin_0_0" index="0" speed="13.84" length="3.42" shape="375.09,-8.45 376.07,-8.19 376.76,-8.06 377.45,-8.01 378.46,-8.00"/>
    </edge>
    <edge id=":merge_begin_1" function="internal">
        <lane id=":merge_begin_1_0" index="0" speed="16.67" length="3.43" shape="375.03,-4.80 378.46,-4.80"/>
        <lane id=":merge_begin_1_1" index="1" speed="16.67" length="3.43" shape="375.03,-1.60 378.46,-1.60"/>
    </edge>
    <edge id=":merge_end_0" function="internal">
        <lane id=":merge_end_0_0" index="0" speed="16.67" length="8.00" shape="566.00,-4.80 574.00,-4.80"/>
        <lane id=":merge_end_0_1" index="1" speed="16.67" length="8.00" shape="566.00,-1.60 574.00,-1.60"/>
    </edge>

    <edge id="main_in" from="start" to="merge_begin" priority="3">
        <lane id="main_in_0" index="0" speed="16.67" length="375.03" shape="0.00,-4.80 375.03,-4.80"/>
        <lane id="main_in_1" index="1" speed="16.67" length="375.03" shape="0.00,-1.60 375.03,-1.60"/>
    </edge>
    <edge id="main_merge" from="merge_begin" to="merge_end" priority="3">
        <lane id="main_merge_0" index="0" speed="16.67" length="187.54" shape="378.46,-8.00 566.00,-8.00"/>
        <lane id="main_merge_1" index="1" speed="16.67" length="187.54" shape="378.46,-4.80 566.00,-4.80"/>
        <lane id="main_merge_2" index="2" speed="16.67" length="187.54" shape="378.46,-1.60 566.00,-1.60"/>
    </edge>
    <edge id="main_out" from="merge_end" to="end" priority="3">
        <lane id="main_out_0" index="0" speed="16.67" length="676.00" shape="574.00,-4.80 1250.00,-4.80"/>
        <lane id="main_out_1" index="1" speed="16.67" length="676.00" shape="574.00,-1.60 1250.00,-1.60"/>
    </edge>
    <edge id="ramp" from="ramp_start" to="merge_begin" priority="1">
        <lane id="ramp_0" index="0" speed="11.00" length="201.78" shape="180.42,-61.54 375.09,-8.45"/>
    </edge>

    <junction id="end" type="dead_end" x="1250.00" y="0.00" incLanes="main_out_0 main_out_1" intLanes="" shape="1250.00,-6.40 1250.00,0.00"/>
    <junction id="merge_begin" type="priority" x="400.00" y="0.00" incLanes="ramp_0 main_in_0 main_in_1" intLanes=":merge_begin_0_0 :merge_begin_1_0 :merge_begin_1_1" shape="378.46,0.00 378.46,-9.60 377.36,-9.62 376.97,-9.65 376.59,-9.72 376.13,-9.83 375.51,-9.99 374.67,-6.91 375.03,-6.40 375.03,0.00">
        <request index="0" response="000" foes="000" cont="0"/>
        <request index="1" response="000" foes="000" cont="0"/>
        <request index="2" response="000" foes="000" cont="0"/>
    </junction>
    <junction id="merge_end" type="priority" x="570.00" y="0.00" incLanes="main_merge_0 main_merge_1 main_merge_2" intLanes=":merge_end_0_0 :merge_end_0_1" shape="574.00,0.00 574.00,-6.40 570.97,-7.23 569.03,-8.77 567.79,-9.36 566.00,-9.60 566.00,0.00">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="ramp_start" type="dead_end" x="180.00" y="-60.00" incLanes="" intLanes="" shape="180.00,-60.00 180.84,-63.09"/>
    <junction id="start" type="dead_end" x="0.00" y="0.00" incLanes="" intLanes="" shape="0.00,0.00 0.00,-6.40"/>

    <connection from="main_in" to="main_merge" fromLane="0" toLane="1" via=":merge_begin_1_0" dir="s" state="M"/>
    <connection from="main_in" to="main_merge" fromLane="1" toLane="2" via=":merge_begin_1_1" dir="s" state="M"/>
    <connection from="main_merge" to="main_out" fromLane="1" toLane="0" via=":merge_end_0_0" dir="s" state="M"/>
    <connection from="main_merge" to="main_out" fromLane="2" toLane="1" via=":merge_end_0_1" dir="s" state="M"/>
    <connection from="ramp" to="main_merge" fromLane="0" toLane="0" via=":merge_begin_0_0" dir="s" state="M"/>

    <connection from=":merge_begin_0" to="main_merge" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_begin_1" to="main_merge" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":merge_begin_1" to="main_merge" fromLane="1" toLane="2" dir="s" state="M"/>
    <connection from=":merge_end_0" to="main_out" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":merge_end_0" to="main_out" fromLane="1" toLane="1" dir="s" state="M"/>

</net>
