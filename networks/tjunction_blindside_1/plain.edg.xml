<?xml version="1.0" encoding="UTF-8"?>
<edges>
    <edge id="main_w" from="west" to="j1" numLanes="2" speed="16.67" priority="3"/>
    <edge id="main_m" from="j1" to="j2" numLanes="2" speed="16.67" priority="3"/>
    <edge id="main_e" from="j2" to="east" numLanes="2" speed="16.67" priority="3"/>
    <edge id="opp_in" from="east" to="j2" numLanes="1" speed="16.67" priority="3"/>
    <edge id="opp_m" from="j2" to="j1" numLanes="1" speed="16.67" priority="3"/>
    <edge id="opp_out" from="j1" to="west" numLanes="1" speed="16.67" priority="3"/>
    <edge id="side1_in" from="south1" to="j1" numLanes="1" speed="13.89" priority="1"/>
    <edge id="side2_in" from="south2" to="j2" numLanes="1" speed="13.89" priority="1"/>
</edges>
