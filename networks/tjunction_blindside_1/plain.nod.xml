<?xml version="1.0" encoding="UTF-8"?>
<!-- Two T-junctions on one east-west main road (2 lanes eastbound, 1 westbound), each
     with a side road from the south that yields to the main road (priority junctions). -->
<nodes>
    <node id="west" x="0.0" y="0.0" type="priority"/>
    <node id="j1" x="450.0" y="0.0" type="priority"/>
    <node id="j2" x="850.0" y="0.0" type="priority"/>
    <node id="east" x="1250.0" y="0.0" type="priority"/>
    <node id="south1" x="450.0" y="-240.0" type="priority"/>
    <node id="south2" x="850.0" y="-240.0" type="priority"/>
</nodes>
