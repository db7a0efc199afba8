<?xml version="1.0" encoding="UTF-8"?>
<!-- Side-road right-turners enter the ego's right lane. -->
<connections>
    <connection from="main_0" to="main_1" fromLane="0" toLane="0"/>
    <connection from="main_0" to="main_1" fromLane="1" toLane="1"/>
    <connection from="opp_1" to="opp_0" fromLane="0" toLane="0"/>
    <connection from="side1_in" to="main_1" fromLane="0" toLane="0"/>
    <connection from="side1_in" to="opp_0" fromLane="0" toLane="0"/>
    <connection from="main_1" to="main_2" fromLane="0" toLane="0"/>
    <connection from="main_1" to="main_2" fromLane="1" toLane="1"/>
    <connection from="opp_2" to="opp_1" fromLane="0" toLane="0"/>
    <connection from="side2_in" to="main_2" fromLane="0" toLane="0"/>
    <connection from="side2_in" to="opp_1" fromLane="0" toLane="0"/>
    <connection from="main_2" to="main_3" fromLane="0" toLane="0"/>
    <connection from="main_2" to="main_3" fromLane="1" toLane="1"/>
    <connection from="opp_3" to="opp_2" fromLane="0" toLane="0"/>
    <connection from="side3_in" to="main_3" fromLane="0" toLane="0"/>
    <connection from="side3_in" to="opp_2" fromLane="0" toLane="0"/>
    <connection from="main_3" to="main_4" fromLane="0" toLane="0"/>
    <connection from="main_3" to="main_4" fromLane="1" toLane="1"/>
    <connection from="opp_4" to="opp_3" fromLane="0" toLane="0"/>
    <connection from="side4_in" to="main_4" fromLane="0" toLane="0"/>
    <connection from="side4_in" to="opp_3" fromLane="0" toLane="0"/>
    <connection from="main_4" to="main_5" fromLane="0" toLane="0"/>
    <connection from="main_4" to="main_5" fromLane="1" toLane="1"/>
    <connection from="opp_5" to="opp_4" fromLane="0" toLane="0"/>
    <connection from="side5_in" to="main_5" fromLane="0" toLane="0"/>
    <connection from="side5_in" to="opp_4" fromLane="0" toLane="0"/>
    <connection from="main_5" to="main_6" fromLane="0" toLane="0"/>
    <connection from="main_5" to="main_6" fromLane="1" toLane="1"/>
    <connection from="opp_6" to="opp_5" fromLane="0" toLane="0"/>
    <connection from="side6_in" to="main_6" fromLane="0" toLane="0"/>
    <connection from="side6_in" to="opp_5" fromLane="0" toLane="0"/>
</connections>
