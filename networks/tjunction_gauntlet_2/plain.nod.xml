<?xml version="1.0" encoding="UTF-8"?>
<!-- 6 T-junctions every 150 m on one main road (2 lanes east, 1 west) -->
<nodes>
    <node id="west" x="0.0" y="0.0" type="priority"/>
    <node id="j1" x="150.0" y="0.0" type="priority"/>
    <node id="j2" x="300.0" y="0.0" type="priority"/>
    <node id="j3" x="450.0" y="0.0" type="priority"/>
    <node id="j4" x="600.0" y="0.0" type="priority"/>
    <node id="j5" x="750.0" y="0.0" type="priority"/>
    <node id="j6" x="900.0" y="0.0" type="priority"/>
    <node id="east" x="1400.0" y="0.0" type="priority"/>
    <node id="south1" x="150.0" y="-240.0" type="priority"/>
    <node id="south2" x="300.0" y="-240.0" type="priority"/>
    <node id="south3" x="450.0" y="-240.0" type="priority"/>
    <node id="south4" x="600.0" y="-240.0" type="priority"/>
    <node id="south5" x="750.0" y="-240.0" type="priority"/>
    <node id="south6" x="900.0" y="-240.0" type="priority"/>
</nodes>
