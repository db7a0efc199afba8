<?xml version="1.0" encoding="UTF-8"?>
<!-- Main road both ways and a side road per junction. -->
<edges>
    <edge id="main_0" from="west" to="j1" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_0" from="j1" to="west" numLanes="1" speed="16.67" priority="3"/>
    <edge id="main_1" from="j1" to="j2" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_1" from="j2" to="j1" numLanes="1" speed="16.67" priority="3"/>
    <edge id="main_2" from="j2" to="j3" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_2" from="j3" to="j2" numLanes="1" speed="16.67" priority="3"/>
    <edge id="main_3" from="j3" to="j4" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_3" from="j4" to="j3" numLanes="1" speed="16.67" priority="3"/>
    <edge id="main_4" from="j4" to="j5" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_4" from="j5" to="j4" numLanes="1" speed="16.67" priority="3"/>
    <edge id="main_5" from="j5" to="j6" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_5" from="j6" to="j5" numLanes="1" speed="16.67" priority="3"/>
    <edge id="main_6" from="j6" to="east" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_6" from="east" to="j6" numLanes="1" speed="16.67" priority="3"/>
    <edge id="side1_in" from="south1" to="j1" numLanes="1" speed="13.89" priority="1"/>
    <edge id="side2_in" from="south2" to="j2" numLanes="1" speed="13.89" priority="1"/>
    <edge id="side3_in" from="south3" to="j3" numLanes="1" speed="13.89" priority="1"/>
    <edge id="side4_in" from="south4" to="j4" numLanes="1" speed="13.89" priority="1"/>
    <edge id="side5_in" from="south5" to="j5" numLanes="1" speed="13.89" priority="1"/>
    <edge id="side6_in" from="south6" to="j6" numLanes="1" speed="13.89" priority="1"/>
</edges>
