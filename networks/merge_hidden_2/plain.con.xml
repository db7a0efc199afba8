<?xml version="1.0" encoding="UTF-8"?>
<!-- The ramp feeds the acceleration lane (lane 0 of main_merge), which ends at merge_end. -->
<connections>
    <connection from="main_in" to="main_merge" fromLane="0" toLane="1"/>
    <connection from="main_in" to="main_merge" fromLane="1" toLane="2"/>
    <connection from="ramp" to="main_merge" fromLane="0" toLane="0"/>
    <connection from="main_merge" to="main_out" fromLane="1" toLane="0"/>
    <connection from="main_merge" to="main_out" fromLane="2" toLane="1"/>
</connections>
