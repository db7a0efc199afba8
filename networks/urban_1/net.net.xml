<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-14T21:39:43.865265+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <sumo-net-file value="/tmp/tmp99advnx5/city.net.xml"/>
    </input>

    <output>
        <output-file value="/work/wt13/networks/urban_1/net.net.xml"/>
    </output>

    <processing>
        <geometry.min-radius.fix.railways value="false"/>
        <geometry.avoid-overlap value="false"/>
        <geometry.max-grade.fix value="false"/>
        <offset.disable-normalization value="true"/>
    </processing>

    <edge_removal>
        <keep-edges.in-boundary value="612,991,991,991,991,812,1009,812,1009,991,1388,991,1388,1009,1009,1009,1009,1188,991,1188,991,1009,612,1009"/>
    </edge_removal>

    <junctions>
        <no-turnarounds value="true"/>
    </junctions>

</netconvertConfiguration>
-->

<net version="1.20" junctionCornerDetail="5" limitTurnSpeed="5.50" avoidOverlap="0" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="600.00,800.00,1400.00,1200.00" origBoundary="0.00,0.00,2000.00,2000.00" projParameter="!"/>

    <edge id=":E5_0" function="internal">
        <lane id=":E5_0_0" index="0" speed="6.51" length="9.03" shape="795.20,1010.40 794.85,1007.95 793.80,1006.20 792.05,1005.15 789.60,1004.80"/>
    </edge>
    <edge id=":E5_1" function="internal">
        <lane id=":E5_1_0" index="0" speed="13.89" length="20.80" shape="795.20,1010.40 795.20,989.60"/>
        <lane id=":E5_1_1" index="1" speed="13.89" length="20.80" shape="798.40,1010.40 798.40,989.60"/>
    </edge>
    <edge id=":E5_3" function="internal">
        <lane id=":E5_3_0" index="0" speed="9.26" length="5.01" shape="798.40,1010.40 799.11,1005.44"/>
    </edge>
    <edge id=":E5_16" function="internal">
        <lane id=":E5_16_0" index="0" speed="9.26" length="14.34" shape="799.11,1005.44 799.15,1005.15 801.40,1001.40 805.15,999.15 810.40,998.40"/>
    </edge>
    <edge id=":E5_4" function="internal">
        <lane id=":E5_4_0" index="0" speed="6.51" length="9.03" shape="810.40,1004.80 807.95,1005.15 806.20,1006.20 805.15,1007.95 804.80,1010.40"/>
    </edge>
    <edge id=":E5_5" function="internal">
        <lane id=":E5_5_0" index="0" speed="13.89" length="20.80" shape="810.40,1004.80 789.60,1004.80"/>
        <lane id=":E5_5_1" index="1" speed="13.89" length="20.80" shape="810.40,1001.60 789.60,1001.60"/>
    </edge>
    <edge id=":E5_7" function="internal">
        <lane id=":E5_7_0" index="0" speed="9.26" length="5.01" shape="810.40,1001.60 805.44,1000.89"/>
    </edge>
    <edge id=":E5_17" function="internal">
        <lane id=":E5_17_0" index="0" speed="9.26" length="14.34" shape="805.44,1000.89 805.15,1000.85 801.40,998.60 799.15,994.85 798.40,989.60"/>
    </edge>
    <edge id=":E5_8" function="internal">
        <lane id=":E5_8_0" index="0" speed="6.51" length="9.03" shape="804.80,989.60 805.15,992.05 806.20,993.80 807.95,994.85 810.40,995.20"/>
    </edge>
    <edge id=":E5_9" function="internal">
        <lane id=":E5_9_0" index="0" speed="13.89" length="20.80" shape="804.80,989.60 804.80,1010.40"/>
        <lane id=":E5_9_1" index="1" speed="13.89" length="20.80" shape="801.60,989.60 801.60,1010.40"/>
    </edge>
    <edge id=":E5_11" function="internal">
        <lane id=":E5_11_0" index="0" speed="9.26" length="5.01" shape="801.60,989.60 800.89,994.56"/>
    </edge>
    <edge id=":E5_18" function="internal">
        <lane id=":E5_18_0" index="0" speed="9.26" length="14.34" shape="800.89,994.56 800.85,994.85 798.60,998.60 794.85,1000.85 789.60,1001.60"/>
    </edge>
    <edge id=":E5_12" function="internal">
        <lane id=":E5_12_0" index="0" speed="6.51" length="9.03" shape="789.60,995.20 792.05,994.85 793.80,993.80 794.85,992.05 795.20,989.60"/>
    </edge>
    <edge id=":E5_13" function="internal">
        <lane id=":E5_13_0" index="0" speed="13.89" length="20.80" shape="789.60,995.20 810.40,995.20"/>
        <lane id=":E5_13_1" index="1" speed="13.89" length="20.80" shape="789.60,998.40 810.40,998.40"/>
    </edge>
    <edge id=":E5_15" function="internal">
        <lane id=":E5_15_0" index="0" speed="9.26" length="5.01" shape="789.60,998.40 794.56,999.11"/>
    </edge>
    <edge id=":E5_19" function="internal">
        <lane id=":E5_19_0" index="0" speed="9.26" length="14.34" shape="794.56,999.11 794.85,999.15 798.60,1001.40 800.85,1005.15 801.60,1010.40"/>
    </edge>
    <edge id=":F5_0" function="internal">
        <lane id=":F5_0_0" index="0" speed="6.51" length="9.03" shape="995.20,1010.40 994.85,1007.95 993.80,1006.20 992.05,1005.15 989.60,1004.80"/>
    </edge>
    <edge id=":F5_1" function="internal">
        <lane id=":F5_1_0" index="0" speed="13.89" length="20.80" shape="995.20,1010.40 995.20,989.60"/>
        <lane id=":F5_1_1" index="1" speed="13.89" length="20.80" shape="998.40,1010.40 998.40,989.60"/>
    </edge>
    <edge id=":F5_3" function="internal">
        <lane id=":F5_3_0" index="0" speed="9.26" length="5.01" shape="998.40,1010.40 999.11,1005.44"/>
    </edge>
    <edge id=":F5_16" function="internal">
        <lane id=":F5_16_0" index="0" speed="9.26" length="14.34" shape="999.11,1005.44 999.15,1005.15 1001.40,1001.40 1005.15,999.15 1010.40,998.40"/>
    </edge>
    <edge id=":F5_4" function="internal">
        <lane id=":F5_4_0" index="0" speed="6.51" length="9.03" shape="1010.40,1004.80 1007.95,1005.15 1006.20,1006.20 1005.15,1007.95 1004.80,1010.40"/>
    </edge>
    <edge id=":F5_5" function="internal">
        <lane id=":F5_5_0" index="0" speed="13.89" length="20.80" shape="1010.40,1004.80 989.60,1004.80"/>
        <lane id=":F5_5_1" index="1" speed="13.89" length="20.80" shape="1010.40,1001.60 989.60,1001.60"/>
    </edge>
    <edge id=":F5_7" function="internal">
        <lane id=":F5_7_0" index="0" speed="9.26" length="5.01" shape="1010.40,1001.60 1005.44,1000.89"/>
    </edge>
    <edge id=":F5_17" function="internal">
        <lane id=":F5_17_0" index="0" speed="9.26" length="14.34" shape="1005.44,1000.89 1005.15,1000.85 1001.40,998.60 999.15,994.85 998.40,989.60"/>
    </edge>
    <edge id=":F5_8" function="internal">
        <lane id=":F5_8_0" index="0" speed="6.51" length="9.03" shape="1004.80,989.60 1005.15,992.05 1006.20,993.80 1007.95,994.85 1010.40,995.20"/>
    </edge>
    <edge id=":F5_9" function="internal">
        <lane id=":F5_9_0" index="0" speed="13.89" length="20.80" shape="1004.80,989.60 1004.80,1010.40"/>
        <lane id=":F5_9_1" index="1" speed="13.89" length="20.80" shape="1001.60,989.60 1001.60,1010.40"/>
    </edge>
    <edge id=":F5_11" function="internal">
        <lane id=":F5_11_0" index="0" speed="9.26" length="5.01" shape="1001.60,989.60 1000.89,994.56"/>
    </edge>
    <edge id=":F5_18" function="internal">
        <lane id=":F5_18_0" index="0" speed="9.26" length="14.34" shape="1000.89,994.56 1000.85,994.85 998.60,998.60 994.85,1000.85 989.60,1001.60"/>
    </edge>
    <edge id=":F5_12" function="internal">
        <lane id=":F5_12_0" index="0" speed="6.51" length="9.03" shape="989.60,995.20 992.05,994.85 993.80,993.80 994.85,992.05 995.20,989.60"/>
    </edge>
    <edge id=":F5_13" function="internal">
        <lane id=":F5_13_0" index="0" speed="13.89" length="20.80" shape="989.60,995.20 1010.40,995.20"/>
        <lane id=":F5_13_1" index="1" speed="13.89" length="20.80" shape="989.60,998.40 1010.40,998.40"/>
    </edge>
    <edge id=":F5_15" function="internal">
        <lane id=":F5_15_0" index="0" speed="9.26" length="5.01" shape="989.60,998.40 994.56,999.11"/>
    </edge>
    <edge id=":F5_19" function="internal">
        <lane id=":F5_19_0" index="0" speed="9.26" length="14.34" shape="994.56,999.11 994.85,999.15 998.60,1001.40 1000.85,1005.15 1001.60,1010.40"/>
    </edge>
    <edge id=":G5_0" function="internal">
        <lane id=":G5_0_0" index="0" speed="6.51" length="9.03" shape="1195.20,1010.40 1194.85,1007.95 1193.80,1006.20 1192.05,1005.15 1189.60,1004.80"/>
    </edge>
    <edge id=":G5_1" function="internal">
        <lane id=":G5_1_0" index="0" speed="13.89" length="20.80" shape="1195.20,1010.40 1195.20,989.60"/>
        <lane id=":G5_1_1" index="1" speed="13.89" length="20.80" shape="1198.40,1010.40 1198.40,989.60"/>
    </edge>
    <edge id=":G5_3" function="internal">
        <lane id=":G5_3_0" index="0" speed="9.26" length="5.01" shape="1198.40,1010.40 1199.11,1005.44"/>
    </edge>
    <edge id=":G5_16" function="internal">
        <lane id=":G5_16_0" index="0" speed="9.26" length="14.34" shape="1199.11,1005.44 1199.15,1005.15 1201.40,1001.40 1205.15,999.15 1210.40,998.40"/>
    </edge>
    <edge id=":G5_4" function="internal">
        <lane id=":G5_4_0" index="0" speed="6.51" length="9.03" shape="1210.40,1004.80 1207.95,1005.15 1206.20,1006.20 1205.15,1007.95 1204.80,1010.40"/>
    </edge>
    <edge id=":G5_5" function="internal">
        <lane id=":G5_5_0" index="0" speed="13.89" length="20.80" shape="1210.40,1004.80 1189.60,1004.80"/>
        <lane id=":G5_5_1" index="1" speed="13.89" length="20.80" shape="1210.40,1001.60 1189.60,1001.60"/>
    </edge>
    <edge id=":G5_7" function="internal">
        <lane id=":G5_7_0" index="0" speed="9.26" length="5.01" shape="1210.40,1001.60 1205.44,1000.89"/>
    </edge>
    <edge id=":G5_17" function="internal">
        <lane id=":G5_17_0" index="0" speed="9.26" length="14.34" shape="1205.44,1000.89 1205.15,1000.85 1201.40,998.60 1199.15,994.85 1198.40,989.60"/>
    </edge>
    <edge id=":G5_8" function="internal">
        <lane id=":G5_8_0" index="0" speed="6.51" length="9.03" shape="1204.80,989.60 1205.15,992.05 1206.20,993.80 1207.95,994.85 1210.40,995.20"/>
    </edge>
    <edge id=":G5_9" function="internal">
        <lane id=":G5_9_0" index="0" speed="13.89" length="20.80" shape="1204.80,989.60 1204.80,1010.40"/>
        <lane id=":G5_9_1" index="1" speed="13.89" length="20.80" shape="1201.60,989.60 1201.60,1010.40"/>
    </edge>
    <edge id=":G5_11" function="internal">
        <lane id=":G5_11_0" index="0" speed="9.26" length="5.01" shape="1201.60,989.60 1200.89,994.56"/>
    </edge>
    <edge id=":G5_18" function="internal">
        <lane id=":G5_18_0" index="0" speed="9.26" length="14.34" shape="1200.89,994.56 1200.85,994.85 1198.60,998.60 1194.85,1000.85 1189.60,1001.60"/>
    </edge>
    <edge id=":G5_12" function="internal">
        <lane id=":G5_12_0" index="0" speed="6.51" length="9.03" shape="1189.60,995.20 1192.05,994.85 1193.80,993.80 1194.85,992.05 1195.20,989.60"/>
    </edge>
    <edge id=":G5_13" function="internal">
        <lane id=":G5_13_0" index="0" speed="13.89" length="20.80" shape="1189.60,995.20 1210.40,995.20"/>
        <lane id=":G5_13_1" index="1" speed="13.89" length="20.80" shape="1189.60,998.40 1210.40,998.40"/>
    </edge>
    <edge id=":G5_15" function="internal">
        <lane id=":G5_15_0" index="0" speed="9.26" length="5.01" shape="1189.60,998.40 1194.56,999.11"/>
    </edge>
    <edge id=":G5_19" function="internal">
        <lane id=":G5_19_0" index="0" speed="9.26" length="14.34" shape="1194.56,999.11 1194.85,999.15 1198.60,1001.40 1200.85,1005.15 1201.60,1010.40"/>
    </edge>

    <edge id="D5E5" from="D5" to="E5" priority="-1">
        <lane id="D5E5_0" index="0" speed="13.89" length="189.60" shape="600.00,995.20 789.60,995.20"/>
        <lane id="D5E5_1" index="1" speed="13.89" length="189.60" shape="600.00,998.40 789.60,998.40"/>
    </edge>
    <edge id="E4E5" from="E4" to="E5" priority="-1">
        <lane id="E4E5_0" index="0" speed="13.89" length="189.60" shape="804.80,800.00 804.80,989.60"/>
        <lane id="E4E5_1" index="1" speed="13.89" length="189.60" shape="801.60,800.00 801.60,989.60"/>
    </edge>
    <edge id="E5D5" from="E5" to="D5" priority="-1">
        <lane id="E5D5_0" index="0" speed="13.89" length="189.60" shape="789.60,1004.80 600.00,1004.80"/>
        <lane id="E5D5_1" index="1" speed="13.89" length="189.60" shape="789.60,1001.60 600.00,1001.60"/>
    </edge>
    <edge id="E5E4" from="E5" to="E4" priority="-1">
        <lane id="E5E4_0" index="0" speed="13.89" length="189.60" shape="795.20,989.60 795.20,800.00"/>
        <lane id="E5E4_1" index="1" speed="13.89" length="189.60" shape="798.40,989.60 798.40,800.00"/>
    </edge>
    <edge id="E5E6" from="E5" to="E6" priority="-1">
        <lane id="E5E6_0" index="0" speed="13.89" length="189.60" shape="804.80,1010.40 804.80,1200.00"/>
        <lane id="E5E6_1" index="1" speed="13.89" length="189.60" shape="801.60,1010.40 801.60,1200.00"/>
    </edge>
    <edge id="E5F5" from="E5" to="F5" priority="-1">
        <lane id="E5F5_0" index="0" speed="13.89" length="179.20" shape="810.40,995.20 989.60,995.20"/>
        <lane id="E5F5_1" index="1" speed="13.89" length="179.20" shape="810.40,998.40 989.60,998.40"/>
    </edge>
    <edge id="E6E5" from="E6" to="E5" priority="-1">
        <lane id="E6E5_0" index="0" speed="13.89" length="189.60" shape="795.20,1200.00 795.20,1010.40"/>
        <lane id="E6E5_1" index="1" speed="13.89" length="189.60" shape="798.40,1200.00 798.40,1010.40"/>
    </edge>
    <edge id="F4F5" from="F4" to="F5" priority="-1">
        <lane id="F4F5_0" index="0" speed="13.89" length="189.60" shape="1004.80,800.00 1004.80,989.60"/>
        <lane id="F4F5_1" index="1" speed="13.89" length="189.60" shape="1001.60,800.00 1001.60,989.60"/>
    </edge>
    <edge id="F5E5" from="F5" to="E5" priority="-1">
        <lane id="F5E5_0" index="0" speed="13.89" length="179.20" shape="989.60,1004.80 810.40,1004.80"/>
        <lane id="F5E5_1" index="1" speed="13.89" length="179.20" shape="989.60,1001.60 810.40,1001.60"/>
    </edge>
    <edge id="F5F4" from="F5" to="F4" priority="-1">
        <lane id="F5F4_0" index="0" speed="13.89" length="189.60" shape="995.20,989.60 995.20,800.00"/>
        <lane id="F5F4_1" index="1" speed="13.89" length="189.60" shape="998.40,989.60 998.40,800.00"/>
    </edge>
    <edge id="F5F6" from="F5" to="F6" priority="-1">
        <lane id="F5F6_0" index="0" speed="13.89" length="189.60" shape="1004.80,1010.40 1004.80,1200.00"/>
        <lane id="F5F6_1" index="1" speed="13.89" length="189.60" shape="1001.60,1010.40 1001.60,1200.00"/>
    </edge>
    <edge id="F5G5" from="F5" to="G5" priority="-1">
        <lane id="F5G5_0" index="0" speed="13.89" length="179.20" shape="1010.40,995.20 1189.60,995.20"/>
        <lane id="F5G5_1" index="1" speed="13.89" length="179.20" shape="1010.40,998.40 1189.60,998.40"/>
    </edge>
    <edge id="F6F5" from="F6" to="F5" priority="-1">
        <lane id="F6F5_0" index="0" speed="13.89" length="189.60" shape="995.20,1200.00 995.20,1010.40"/>
        <lane id="F6F5_1" index="1" speed="13.89" length="189.60" shape="998.40,1200.00 998.40,1010.40"/>
    </edge>
    <edge id="G4G5" from="G4" to="G5" priority="-1">
        <lane id="G4G5_0" index="0" speed="13.89" length="189.60" shape="1204.80,800.00 1204.80,989.60"/>
        <lane id="G4G5_1" index="1" speed="13.89" length="189.60" shape="1201.60,800.00 1201.60,989.60"/>
    </edge>
    <edge id="G5F5" from="G5" to="F5" priority="-1">
        <lane id="G5F5_0" index="0" speed="13.89" length="179.20" shape="1189.60,1004.80 1010.40,1004.80"/>
        <lane id="G5F5_1" index="1" speed="13.89" length="179.20" shape="1189.60,1001.60 1010.40,1001.60"/>
    </edge>
    <edge id="G5G4" from="G5" to="G4" priority="-1">
        <lane id="G5G4_0" index="0" speed="13.89" length="189.60" shape="1195.20,989.60 1195.20,800.00"/>
        <lane id="G5G4_1" index="1" speed="13.89" length="189.60" shape="1198.40,989.60 1198.40,800.00"/>
    </edge>
    <edge id="G5G6" from="G5" to="G6" priority="-1">
        <lane id="G5G6_0" index="0" speed="13.89" length="189.60" shape="1204.80,1010.40 1204.80,1200.00"/>
        <lane id="G5G6_1" index="1" speed="13.89" length="189.60" shape="1201.60,1010.40 1201.60,1200.00"/>
    </edge>
    <edge id="G5H5" from="G5" to="H5" priority="-1">
        <lane id="G5H5_0" index="0" speed="13.89" length="189.60" shape="1210.40,995.20 1400.00,995.20"/>
        <lane id="G5H5_1" index="1" speed="13.89" length="189.60" shape="1210.40,998.40 1400.00,998.40"/>
    </edge>
    <edge id="G6G5" from="G6" to="G5" priority="-1">
        <lane id="G6G5_0" index="0" speed="13.89" length="189.60" shape="1195.20,1200.00 1195.20,1010.40"/>
        <lane id="G6G5_1" index="1" speed="13.89" length="189.60" shape="1198.40,1200.00 1198.40,1010.40"/>
    </edge>
    <edge id="H5G5" from="H5" to="G5" priority="-1">
        <lane id="H5G5_0" index="0" speed="13.89" length="189.60" shape="1400.00,1004.80 1210.40,1004.80"/>
        <lane id="H5G5_1" index="1" speed="13.89" length="189.60" shape="1400.00,1001.60 1210.40,1001.60"/>
    </edge>

    <tlLogic id="E5" type="static" programID="0" offset="0">
        <phase duration="42" state="GGGgrrrrGGGgrrrr"/>
        <phase duration="3"  state="yyyyrrrryyyyrrrr"/>
        <phase duration="42" state="rrrrGGGgrrrrGGGg"/>
        <phase duration="3"  state="rrrryyyyrrrryyyy"/>
    </tlLogic>
    <tlLogic id="F5" type="static" programID="0" offset="0">
        <phase duration="42" state="GGGgrrrrGGGgrrrr"/>
        <phase duration="3"  state="yyyyrrrryyyyrrrr"/>
        <phase duration="42" state="rrrrGGGgrrrrGGGg"/>
        <phase duration="3"  state="rrrryyyyrrrryyyy"/>
    </tlLogic>
    <tlLogic id="G5" type="static" programID="0" offset="0">
        <phase duration="42" state="GGGgrrrrGGGgrrrr"/>
        <phase duration="3"  state="yyyyrrrryyyyrrrr"/>
        <phase duration="42" state="rrrrGGGgrrrrGGGg"/>
        <phase duration="3"  state="rrrryyyyrrrryyyy"/>
    </tlLogic>

    <junction id="D5" type="dead_end" x="600.00" y="1000.00" incLanes="E5D5_0 E5D5_1" intLanes="" shape="600.00,1000.00 600.00,1006.40 600.00,1000.00"/>
    <junction id="E4" type="dead_end" x="800.00" y="800.00" incLanes="E5E4_0 E5E4_1" intLanes="" shape="800.00,800.00 793.60,800.00 800.00,800.00"/>
    <junction id="E5" type="traffic_light" x="800.00" y="1000.00" incLanes="E6E5_0 E6E5_1 F5E5_0 F5E5_1 E4E5_0 E4E5_1 D5E5_0 D5E5_1" intLanes=":E5_0_0 :E5_1_0 :E5_1_1 :E5_16_0 :E5_4_0 :E5_5_0 :E5_5_1 :E5_17_0 :E5_8_0 :E5_9_0 :E5_9_1 :E5_18_0 :E5_12_0 :E5_13_0 :E5_13_1 :E5_19_0" shape="793.60,1010.40 806.40,1010.40 806.84,1008.18 807.40,1007.40 808.18,1006.84 809.18,1006.51 810.40,1006.40 810.40,993.60 808.18,993.16 807.40,992.60 806.84,991.82 806.51,990.82 806.40,989.60 793.60,989.60 793.16,991.82 792.60,992.60 791.82,993.16 790.82,993.49 789.60,993.60 789.60,1006.40 791.82,1006.84 792.60,1007.40 793.16,1008.18 793.49,1009.18">
        <request index="0"  response="0000000000000000" foes="0000000001100000" cont="0"/>
        <request index="1"  response="1000000000000000" foes="1111100011100000" cont="0"/>
        <request index="2"  response="1000000010000000" foes="1111100011100000" cont="0"/>
        <request index="3"  response="1000011010000000" foes="1110011011100000" cont="1"/>
        <request index="4"  response="0000011000000000" foes="0000011000000000" cont="0"/>
        <request index="5"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="6"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="7"  response="0110111000001110" foes="0110111000001110" cont="1"/>
        <request index="8"  response="0000000000000000" foes="0110000000000000" cont="0"/>
        <request index="9"  response="0000000010000000" foes="1110000011111000" cont="0"/>
        <request index="10" response="1000000010000000" foes="1110000011111000" cont="0"/>
        <request index="11" response="1000000010000110" foes="1110000011100110" cont="1"/>
        <request index="12" response="0000000000000110" foes="0000000000000110" cont="0"/>
        <request index="13" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="14" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="15" response="0000111001101110" foes="0000111001101110" cont="1"/>
    </junction>
    <junction id="E6" type="dead_end" x="800.00" y="1200.00" incLanes="E5E6_0 E5E6_1" intLanes="" shape="800.00,1200.00 806.40,1200.00 800.00,1200.00"/>
    <junction id="F4" type="dead_end" x="1000.00" y="800.00" incLanes="F5F4_0 F5F4_1" intLanes="" shape="1000.00,800.00 993.60,800.00 1000.00,800.00"/>
    <junction id="F5" type="traffic_light" x="1000.00" y="1000.00" incLanes="F6F5_0 F6F5_1 G5F5_0 G5F5_1 F4F5_0 F4F5_1 E5F5_0 E5F5_1" intLanes=":F5_0_0 :F5_1_0 :F5_1_1 :F5_16_0 :F5_4_0 :F5_5_0 :F5_5_1 :F5_17_0 :F5_8_0 :F5_9_0 :F5_9_1 :F5_18_0 :F5_12_0 :F5_13_0 :F5_13_1 :F5_19_0" shape="993.60,1010.40 1006.40,1010.40 1006.84,1008.18 1007.40,1007.40 1008.18,1006.84 1009.18,1006.51 1010.40,1006.40 1010.40,993.60 1008.18,993.16 1007.40,992.60 1006.84,991.82 1006.51,990.82 1006.40,989.60 993.60,989.60 993.16,991.82 992.60,992.60 991.82,993.16 990.82,993.49 989.60,993.60 989.60,1006.40 991.82,1006.84 992.60,1007.40 993.16,1008.18 993.49,1009.18">
        <request index="0"  response="0000000000000000" foes="0000000001100000" cont="0"/>
        <request index="1"  response="1000000000000000" foes="1111100011100000" cont="0"/>
        <request index="2"  response="1000000010000000" foes="1111100011100000" cont="0"/>
        <request index="3"  response="1000011010000000" foes="1110011011100000" cont="1"/>
        <request index="4"  response="0000011000000000" foes="0000011000000000" cont="0"/>
        <request index="5"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="6"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="7"  response="0110111000001110" foes="0110111000001110" cont="1"/>
        <request index="8"  response="0000000000000000" foes="0110000000000000" cont="0"/>
        <request index="9"  response="0000000010000000" foes="1110000011111000" cont="0"/>
        <request index="10" response="1000000010000000" foes="1110000011111000" cont="0"/>
        <request index="11" response="1000000010000110" foes="1110000011100110" cont="1"/>
        <request index="12" response="0000000000000110" foes="0000000000000110" cont="0"/>
        <request index="13" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="14" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="15" response="0000111001101110" foes="0000111001101110" cont="1"/>
    </junction>
    <junction id="F6" type="dead_end" x="1000.00" y="1200.00" incLanes="F5F6_0 F5F6_1" intLanes="" shape="1000.00,1200.00 1006.40,1200.00 1000.00,1200.00"/>
    <junction id="G4" type="dead_end" x="1200.00" y="800.00" incLanes="G5G4_0 G5G4_1" intLanes="" shape="1200.00,800.00 1193.60,800.00 1200.00,800.00"/>
    <junction id="G5" type="traffic_light" x="1200.00" y="1000.00" incLanes="G6G5_0 G6G5_1 H5G5_0 H5G5_1 G4G5_0 G4G5_1 F5G5_0 F5G5_1" intLanes=":G5_0_0 :G5_1_0 :G5_1_1 :G5_16_0 :G5_4_0 :G5_5_0 :G5_5_1 :G5_17_0 :G5_8_0 :G5_9_0 :G5_9_1 :G5_18_0 :G5_12_0 :G5_13_0 :G5_13_1 :G5_19_0" shape="1193.60,1010.40 1206.40,1010.40 1206.84,1008.18 1207.40,1007.40 1208.18,1006.84 1209.18,1006.51 1210.40,1006.40 1210.40,993.60 1208.18,993.16 1207.40,992.60 1206.84,991.82 1206.51,990.82 1206.40,989.60 1193.60,989.60 1193.16,991.82 1192.60,992.60 1191.82,993.16 1190.82,993.49 1189.60,993.60 1189.60,1006.40 1191.82,1006.84 1192.60,1007.40 1193.16,1008.18 1193.49,1009.18">
        <request index="0"  response="0000000000000000" foes="0000000001100000" cont="0"/>
        <request index="1"  response="1000000000000000" foes="1111100011100000" cont="0"/>
        <request index="2"  response="1000000010000000" foes="1111100011100000" cont="0"/>
        <request index="3"  response="1000011010000000" foes="1110011011100000" cont="1"/>
        <request index="4"  response="0000011000000000" foes="0000011000000000" cont="0"/>
        <request index="5"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="6"  response="0000111000001111" foes="1000111000001111" cont="0"/>
        <request index="7"  response="0110111000001110" foes="0110111000001110" cont="1"/>
        <request index="8"  response="0000000000000000" foes="0110000000000000" cont="0"/>
        <request index="9"  response="0000000010000000" foes="1110000011111000" cont="0"/>
        <request index="10" response="1000000010000000" foes="1110000011111000" cont="0"/>
        <request index="11" response="1000000010000110" foes="1110000011100110" cont="1"/>
        <request index="12" response="0000000000000110" foes="0000000000000110" cont="0"/>
        <request index="13" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="14" response="0000111100001110" foes="0000111110001110" cont="0"/>
        <request index="15" response="0000111001101110" foes="0000111001101110" cont="1"/>
    </junction>
    <junction id="G6" type="dead_end" x="1200.00" y="1200.00" incLanes="G5G6_0 G5G6_1" intLanes="" shape="1200.00,1200.00 1206.40,1200.00 1200.00,1200.00"/>
    <junction id="H5" type="dead_end" x="1400.00" y="1000.00" incLanes="G5H5_0 G5H5_1" intLanes="" shape="1400.00,1000.00 1400.00,993.60 1400.00,1000.00"/>

    <junction id=":E5_16_0" type="internal" x="799.11" y="1005.44" incLanes=":E5_3_0 E4E5_0 E4E5_1" intLanes=":E5_5_0 :E5_5_1 :E5_7_0 :E5_8_0 :E5_9_0 :E5_9_1 :E5_13_0 :E5_13_1 :E5_15_0"/>
    <junction id=":E5_17_0" type="internal" x="805.44" y="1000.89" incLanes=":E5_7_0 D5E5_0 D5E5_1" intLanes=":E5_1_0 :E5_1_1 :E5_3_0 :E5_9_0 :E5_9_1 :E5_11_0 :E5_12_0 :E5_13_0 :E5_13_1"/>
    <junction id=":E5_18_0" type="internal" x="800.89" y="994.56" incLanes=":E5_11_0 E6E5_0 E6E5_1" intLanes=":E5_0_0 :E5_1_0 :E5_1_1 :E5_5_0 :E5_5_1 :E5_7_0 :E5_13_0 :E5_13_1 :E5_15_0"/>
    <junction id=":E5_19_0" type="internal" x="794.56" y="999.11" incLanes=":E5_15_0 F5E5_0 F5E5_1" intLanes=":E5_1_0 :E5_1_1 :E5_3_0 :E5_4_0 :E5_5_0 :E5_5_1 :E5_9_0 :E5_9_1 :E5_11_0"/>
    <junction id=":F5_16_0" type="internal" x="999.11" y="1005.44" incLanes=":F5_3_0 F4F5_0 F4F5_1" intLanes=":F5_5_0 :F5_5_1 :F5_7_0 :F5_8_0 :F5_9_0 :F5_9_1 :F5_13_0 :F5_13_1 :F5_15_0"/>
    <junction id=":F5_17_0" type="internal" x="1005.44" y="1000.89" incLanes=":F5_7_0 E5F5_0 E5F5_1" intLanes=":F5_1_0 :F5_1_1 :F5_3_0 :F5_9_0 :F5_9_1 :F5_11_0 :F5_12_0 :F5_13_0 :F5_13_1"/>
    <junction id=":F5_18_0" type="internal" x="1000.89" y="994.56" incLanes=":F5_11_0 F6F5_0 F6F5_1" intLanes=":F5_0_0 :F5_1_0 :F5_1_1 :F5_5_0 :F5_5_1 :F5_7_0 :F5_13_0 :F5_13_1 :F5_15_0"/>
    <junction id=":F5_19_0" type="internal" x="994.56" y="999.11" incLanes=":F5_15_0 G5F5_0 G5F5_1" intLanes=":F5_1_0 :F5_1_1 :F5_3_0 :F5_4_0 :F5_5_0 :F5_5_1 :F5_9_0 :F5_9_1 :F5_11_0"/>
    <junction id=":G5_16_0" type="internal" x="1199.11" y="1005.44" incLanes=":G5_3_0 G4G5_0 G4G5_1" intLanes=":G5_5_0 :G5_5_1 :G5_7_0 :G5_8_0 :G5_9_0 :G5_9_1 :G5_13_0 :G5_13_1 :G5_15_0"/>
    <junction id=":G5_17_0" type="internal" x="1205.44" y="1000.89" incLanes=":G5_7_0 F5G5_0 F5G5_1" intLanes=":G5_1_0 :G5_1_1 :G5_3_0 :G5_9_0 :G5_9_1 :G5_11_0 :G5_12_0 :G5_13_0 :G5_13_1"/>
    <junction id=":G5_18_0" type="internal" x="1200.89" y="994.56" incLanes=":G5_11_0 G6G5_0 G6G5_1" intLanes=":G5_0_0 :G5_1_0 :G5_1_1 :G5_5_0 :G5_5_1 :G5_7_0 :G5_13_0 :G5_13_1 :G5_15_0"/>
    <junction id=":G5_19_0" type="internal" x="1194.56" y="999.11" incLanes=":G5_15_0 H5G5_0 H5G5_1" intLanes=":G5_1_0 :G5_1_1 :G5_3_0 :G5_4_0 :G5_5_0 :G5_5_1 :G5_9_0 :G5_9_1 :G5_11_0"/>

    <connection from="D5E5" to="E5E4" fromLane="0" toLane="0" via=":E5_12_0" tl="E5" linkIndex="12" dir="r" state="o"/>
    <connection from="D5E5" to="E5F5" fromLane="0" toLane="0" via=":E5_13_0" tl="E5" linkIndex="13" dir="s" state="o"/>
    <connection from="D5E5" to="E5F5" fromLane="1" toLane="1" via=":E5_13_1" tl="E5" linkIndex="14" dir="s" state="o"/>
    <connection from="D5E5" to="E5E6" fromLane="1" toLane="1" via=":E5_15_0" tl="E5" linkIndex="15" dir="l" state="o"/>
    <connection from="E4E5" to="E5F5" fromLane="0" toLane="0" via=":E5_8_0" tl="E5" linkIndex="8" dir="r" state="O"/>
    <connection from="E4E5" to="E5E6" fromLane="0" toLane="0" via=":E5_9_0" tl="E5" linkIndex="9" dir="s" state="O"/>
    <connection from="E4E5" to="E5E6" fromLane="1" toLane="1" via=":E5_9_1" tl="E5" linkIndex="10" dir="s" state="O"/>
    <connection from="E4E5" to="E5D5" fromLane="1" toLane="1" via=":E5_11_0" tl="E5" linkIndex="11" dir="l" state="o"/>
    <connection from="E5F5" to="F5F4" fromLane="0" toLane="0" via=":F5_12_0" tl="F5" linkIndex="12" dir="r" state="o"/>
    <connection from="E5F5" to="F5G5" fromLane="0" toLane="0" via=":F5_13_0" tl="F5" linkIndex="13" dir="s" state="o"/>
    <connection from="E5F5" to="F5G5" fromLane="1" toLane="1" via=":F5_13_1" tl="F5" linkIndex="14" dir="s" state="o"/>
    <connection from="E5F5" to="F5F6" fromLane="1" toLane="1" via=":F5_15_0" tl="F5" linkIndex="15" dir="l" state="o"/>
    <connection from="E6E5" to="E5D5" fromLane="0" toLane="0" via=":E5_0_0" tl="E5" linkIndex="0" dir="r" state="O"/>
    <connection from="E6E5" to="E5E4" fromLane="0" toLane="0" via=":E5_1_0" tl="E5" linkIndex="1" dir="s" state="O"/>
    <connection from="E6E5" to="E5E4" fromLane="1" toLane="1" via=":E5_1_1" tl="E5" linkIndex="2" dir="s" state="O"/>
    <connection from="E6E5" to="E5F5" fromLane="1" toLane="1" via=":E5_3_0" tl="E5" linkIndex="3" dir="l" state="o"/>
    <connection from="F4F5" to="F5G5" fromLane="0" toLane="0" via=":F5_8_0" tl="F5" linkIndex="8" dir="r" state="O"/>
    <connection from="F4F5" to="F5F6" fromLane="0" toLane="0" via=":F5_9_0" tl="F5" linkIndex="9" dir="s" state="O"/>
    <connection from="F4F5" to="F5F6" fromLane="1" toLane="1" via=":F5_9_1" tl="F5" linkIndex="10" dir="s" state="O"/>
    <connection from="F4F5" to="F5E5" fromLane="1" toLane="1" via=":F5_11_0" tl="F5" linkIndex="11" dir="l" state="o"/>
    <connection from="F5E5" to="E5E6" fromLane="0" toLane="0" via=":E5_4_0" tl="E5" linkIndex="4" dir="r" state="o"/>
    <connection from="F5E5" to="E5D5" fromLane="0" toLane="0" via=":E5_5_0" tl="E5" linkIndex="5" dir="s" state="o"/>
    <connection from="F5E5" to="E5D5" fromLane="1" toLane="1" via=":E5_5_1" tl="E5" linkIndex="6" dir="s" state="o"/>
    <connection from="F5E5" to="E5E4" fromLane="1" toLane="1" via=":E5_7_0" tl="E5" linkIndex="7" dir="l" state="o"/>
    <connection from="F5G5" to="G5G4" fromLane="0" toLane="0" via=":G5_12_0" tl="G5" linkIndex="12" dir="r" state="o"/>
    <connection from="F5G5" to="G5H5" fromLane="0" toLane="0" via=":G5_13_0" tl="G5" linkIndex="13" dir="s" state="o"/>
    <connection from="F5G5" to="G5H5" fromLane="1" toLane="1" via=":G5_13_1" tl="G5" linkIndex="14" dir="s" state="o"/>
    <connection from="F5G5" to="G5G6" fromLane="1" toLane="1" via=":G5_15_0" tl="G5" linkIndex="15" dir="l" state="o"/>
    <connection from="F6F5" to="F5E5" fromLane="0" toLane="0" via=":F5_0_0" tl="F5" linkIndex="0" dir="r" state="O"/>
    <connection from="F6F5" to="F5F4" fromLane="0" toLane="0" via=":F5_1_0" tl="F5" linkIndex="1" dir="s" state="O"/>
    <connection from="F6F5" to="F5F4" fromLane="1" toLane="1" via=":F5_1_1" tl="F5" linkIndex="2" dir="s" state="O"/>
    <connection from="F6F5" to="F5G5" fromLane="1" toLane="1" via=":F5_3_0" tl="F5" linkIndex="3" dir="l" state="o"/>
    <connection from="G4G5" to="G5H5" fromLane="0" toLane="0" via=":G5_8_0" tl="G5" linkIndex="8" dir="r" state="O"/>
    <connection from="G4G5" to="G5G6" fromLane="0" toLane="0" via=":G5_9_0" tl="G5" linkIndex="9" dir="s" state="O"/>
    <connection from="G4G5" to="G5G6" fromLane="1" toLane="1" via=":G5_9_1" tl="G5" linkIndex="10" dir="s" state="O"/>
    <connection from="G4G5" to="G5F5" fromLane="1" toLane="1" via=":G5_11_0" tl="G5" linkIndex="11" dir="l" state="o"/>
    <connection from="G5F5" to="F5F6" fromLane="0" toLane="0" via=":F5_4_0" tl="F5" linkIndex="4" dir="r" state="o"/>
    <connection from="G5F5" to="F5E5" fromLane="0" toLane="0" via=":F5_5_0" tl="F5" linkIndex="5" dir="s" state="o"/>
    <connection from="G5F5" to="F5E5" fromLane="1" toLane="1" via=":F5_5_1" tl="F5" linkIndex="6" dir="s" state="o"/>
    <connection from="G5F5" to="F5F4" fromLane="1" toLane="1" via=":F5_7_0" tl="F5" linkIndex="7" dir="l" state="o"/>
    <connection from="G6G5" to="G5F5" fromLane="0" toLane="0" via=":G5_0_0" tl="G5" linkIndex="0" dir="r" state="O"/>
    <connection from="G6G5" to="G5G4" fromLane="0" toLane="0" via=":G5_1_0" tl="G5" linkIndex="1" dir="s" state="O"/>
    <connection from="G6G5" to="G5G4" fromLane="1" toLane="1" via=":G5_1_1" tl="G5" linkIndex="2" dir="s" state="O"/>
    <connection from="G6G5" to="G5H5" fromLane="1" toLane="1" via=":G5_3_0" tl="G5" linkIndex="3" dir="l" state="o"/>
    <connection from="H5G5" to="G5G6" fromLane="0" toLane="0" via=":G5_4_0" tl="G5" linkIndex="4" dir="r" state="o"/>
    <connection from="H5G5" to="G5F5" fromLane="0" toLane="0" via=":G5_5_0" tl="G5" linkIndex="5" dir="s" state="o"/>
    <connection from="H5G5" to="G5F5" fromLane="1" toLane="1" via=":G5_5_1" tl="G5" linkIndex="6" dir="s" state="o"/>
    <connection from="H5G5" to="G5G4" fromLane="1" toLane="1" via=":G5_7_0" tl="G5" linkIndex="7" dir="l" state="o"/>

    <connection from=":E5_0" to="E5D5" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E5_1" to="E5E4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":E5_1" to="E5E4" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":E5_3" to="E5F5" fromLane="0" toLane="1" via=":E5_16_0" dir="l" state="m"/>
    <connection from=":E5_16" to="E5F5" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":E5_4" to="E5E6" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E5_5" to="E5D5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":E5_5" to="E5D5" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":E5_7" to="E5E4" fromLane="0" toLane="1" via=":E5_17_0" dir="l" state="m"/>
    <connection from=":E5_17" to="E5E4" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":E5_8" to="E5F5" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E5_9" to="E5E6" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":E5_9" to="E5E6" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":E5_11" to="E5D5" fromLane="0" toLane="1" via=":E5_18_0" dir="l" state="m"/>
    <connection from=":E5_18" to="E5D5" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":E5_12" to="E5E4" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E5_13" to="E5F5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":E5_13" to="E5F5" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":E5_15" to="E5E6" fromLane="0" toLane="1" via=":E5_19_0" dir="l" state="m"/>
    <connection from=":E5_19" to="E5E6" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":F5_0" to="F5E5" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":F5_1" to="F5F4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":F5_1" to="F5F4" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":F5_3" to="F5G5" fromLane="0" toLane="1" via=":F5_16_0" dir="l" state="m"/>
    <connection from=":F5_16" to="F5G5" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":F5_4" to="F5F6" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":F5_5" to="F5E5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":F5_5" to="F5E5" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":F5_7" to="F5F4" fromLane="0" toLane="1" via=":F5_17_0" dir="l" state="m"/>
    <connection from=":F5_17" to="F5F4" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":F5_8" to="F5G5" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":F5_9" to="F5F6" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":F5_9" to="F5F6" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":F5_11" to="F5E5" fromLane="0" toLane="1" via=":F5_18_0" dir="l" state="m"/>
    <connection from=":F5_18" to="F5E5" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":F5_12" to="F5F4" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":F5_13" to="F5G5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":F5_13" to="F5G5" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":F5_15" to="F5F6" fromLane="0" toLane="1" via=":F5_19_0" dir="l" state="m"/>
    <connection from=":F5_19" to="F5F6" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":G5_0" to="G5F5" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":G5_1" to="G5G4" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":G5_1" to="G5G4" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":G5_3" to="G5H5" fromLane="0" toLane="1" via=":G5_16_0" dir="l" state="m"/>
    <connection from=":G5_16" to="G5H5" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":G5_4" to="G5G6" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":G5_5" to="G5F5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":G5_5" to="G5F5" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":G5_7" to="G5G4" fromLane="0" toLane="1" via=":G5_17_0" dir="l" state="m"/>
    <connection from=":G5_17" to="G5G4" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":G5_8" to="G5H5" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":G5_9" to="G5G6" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":G5_9" to="G5G6" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":G5_11" to="G5F5" fromLane="0" toLane="1" via=":G5_18_0" dir="l" state="m"/>
    <connection from=":G5_18" to="G5F5" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":G5_12" to="G5G4" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":G5_13" to="G5H5" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":G5_13" to="G5H5" fromLane="1" toLane="1" dir="s" state="M"/>
    <connection from=":G5_15" to="G5G6" fromLane="0" toLane="1" via=":G5_19_0" dir="l" state="m"/>
    <connection from=":G5_19" to="G5G6" fromLane="0" toLane="1" dir="l" state="M"/>

</net>
