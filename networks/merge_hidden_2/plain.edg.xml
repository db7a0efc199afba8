<?xml version="1.0" encoding="UTF-8"?>
<edges>
    <edge id="main_in" from="start" to="merge_begin" numLanes="2" speed="16.67" priority="3"/>
    <edge id="main_merge" from="merge_begin" to="merge_end" numLanes="3" speed="16.67" priority="3"/>
    <edge id="main_out" from="merge_end" to="end" numLanes="2" speed="16.67" priority="3"/>
    <edge id="ramp" from="ramp_start" to="merge_begin" numLanes="1" speed="11.0" priority="1"/>
</edges>
