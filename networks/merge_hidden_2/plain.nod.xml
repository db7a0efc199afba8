<?xml version="1.0" encoding="UTF-8"?>
<!-- On-ramp merge: two-lane main road, 170 m acceleration lane, two lanes on. -->
<nodes>
    <node id="start" x="0.0" y="0.0" type="priority"/>
    <node id="merge_begin" x="400.0" y="0.0" type="priority"/>
    <node id="merge_end" x="570.0" y="0.0" type="priority"/>
    <node id="end" x="1250.0" y="0.0" type="priority"/>
    <node id="ramp_start" x="180.0" y="-60.0" type="priority"/>
</nodes>
