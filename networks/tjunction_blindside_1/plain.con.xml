<?xml version="1.0" encoding="UTF-8"?>
<!-- Side-road right-turners enter the ego's right lane; left-turners cross both of its lanes. -->
<connections>
    <connection from="main_w" to="main_m" fromLane="0" toLane="0"/>
    <connection from="main_w" to="main_m" fromLane="1" toLane="1"/>
    <connection from="main_m" to="main_e" fromLane="0" toLane="0"/>
    <connection from="main_m" to="main_e" fromLane="1" toLane="1"/>
    <connection from="opp_in" to="opp_m" fromLane="0" toLane="0"/>
    <connection from="opp_m" to="opp_out" fromLane="0" toLane="0"/>
    <connection from="side1_in" to="main_m" fromLane="0" toLane="0"/>
    <connection from="side1_in" to="opp_out" fromLane="0" toLane="0"/>
    <connection from="side2_in" to="main_e" fromLane="0" toLane="0"/>
    <connection from="side2_in" to="opp_m" fromLane="0" toLane="0"/>
</connections>
