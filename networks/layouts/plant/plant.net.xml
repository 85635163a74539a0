<?xml version="1.0" encoding="UTF-8"?>

<!-- generated on 2026-12-13T18:02:50.178217+00:00 by Eclipse SUMO netconvert 1.28.0
<netconvertConfiguration xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/netconvertConfiguration.xsd">

    <input>
        <node-files value="networks/layouts/plant/plant.nod.xml"/>
        <edge-files value="networks/layouts/plant/plant.edg.xml"/>
        <connection-files value="networks/layouts/plant/plant.con.xml"/>
    </input>

    <output>
        <output-file value="/work/wt-floor/networks/layouts/plant/.plant.net.xml.lptxhcxw.tmp"/>
    </output>

    <processing>
        <offset.disable-normalization value="true"/>
    </processing>

    <building_defaults>
        <default.lanewidth value="1.0"/>
        <default.speed value="1.0"/>
        <default.allow value="custom1"/>
        <default.junctions.radius value="0.5"/>
    </building_defaults>

    <junctions>
        <junctions.corner-detail value="0"/>
    </junctions>

    <report>
        <no-warnings value="true"/>
    </report>

</netconvertConfiguration>
-->

<net version="1.20" limitTurnSpeed="5.50" xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://sumo.dlr.de/xsd/net_file.xsd">

    <location netOffset="0.00,0.00" convBoundary="0.00,0.00,110.00,85.00" origBoundary="0.00,0.00,110.00,85.00" projParameter="!"/>

    <edge id=":BAY_0" function="internal">
        <lane id=":BAY_0_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="40.50,85.00 40.25,85.38 40.00,85.50 39.75,85.38 39.50,85.00"/>
    </edge>
    <edge id=":C0_0" function="internal">
        <lane id=":C0_0_0" index="0" allow="custom1" speed="1.00" length="2.67" width="1.00" shape="39.50,2.67 39.48,1.91 39.38,1.21 39.08,0.70 38.50,0.50"/>
    </edge>
    <edge id=":C0_1" function="internal">
        <lane id=":C0_1_0" index="0" allow="custom1" speed="1.00" length="0.39" width="1.00" shape="39.50,2.67 39.55,2.28"/>
    </edge>
    <edge id=":C0_2" function="internal">
        <lane id=":C0_2_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="39.50,2.67 39.75,2.30 40.00,2.17"/>
    </edge>
    <edge id=":C0_9" function="internal">
        <lane id=":C0_9_0" index="0" allow="custom1" speed="1.00" length="4.75" width="1.00" shape="39.55,2.28 39.70,1.20 40.31,0.55 41.33,0.72 42.76,1.71"/>
    </edge>
    <edge id=":C0_10" function="internal">
        <lane id=":C0_10_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="40.00,2.17 40.25,2.30 40.50,2.67"/>
    </edge>
    <edge id=":C0_3" function="internal">
        <lane id=":C0_3_0" index="0" allow="custom1" speed="1.00" length="2.38" width="1.00" shape="42.11,2.46 41.40,1.96 40.90,1.83 40.60,2.07 40.50,2.67"/>
    </edge>
    <edge id=":C0_4" function="internal">
        <lane id=":C0_4_0" index="0" allow="custom1" speed="1.00" length="4.27" width="1.00" shape="42.11,2.46 41.17,1.59 40.49,0.98 39.71,0.62 38.50,0.50"/>
    </edge>
    <edge id=":C0_5" function="internal">
        <lane id=":C0_5_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="42.11,2.46 41.98,2.03 42.05,1.76 42.31,1.65 42.76,1.71"/>
    </edge>
    <edge id=":C0_6" function="internal">
        <lane id=":C0_6_0" index="0" allow="custom1" speed="1.00" length="2.23" width="1.00" shape="43.20,0.50 42.48,0.58 42.17,0.80 42.26,1.18 42.76,1.71"/>
    </edge>
    <edge id=":C0_7" function="internal">
        <lane id=":C0_7_0" index="0" allow="custom1" speed="1.00" length="3.94" width="1.00" shape="43.20,0.50 42.02,0.64 41.18,1.04 40.67,1.72 40.50,2.67"/>
    </edge>
    <edge id=":C0_8" function="internal">
        <lane id=":C0_8_0" index="0" allow="custom1" speed="1.00" length="4.70" width="1.00" shape="43.20,0.50 38.50,0.50"/>
    </edge>
    <edge id=":C1_0" function="internal">
        <lane id=":C1_0_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="39.50,32.50 39.44,32.06 39.25,31.75 38.94,31.56 38.50,31.50"/>
    </edge>
    <edge id=":C1_1" function="internal">
        <lane id=":C1_1_0" index="0" allow="custom1" speed="1.00" length="5.00" width="1.00" shape="39.50,32.50 39.50,27.50"/>
    </edge>
    <edge id=":C1_2" function="internal">
        <lane id=":C1_2_0" index="0" allow="custom1" speed="1.00" length="3.85" width="1.00" shape="39.50,32.50 39.67,31.52 40.12,30.55 40.77,29.80 41.50,29.50"/>
    </edge>
    <edge id=":C1_3" function="internal">
        <lane id=":C1_3_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="39.50,32.50 39.75,32.12 40.00,32.00 40.25,32.12 40.50,32.50"/>
    </edge>
    <edge id=":C1_4" function="internal">
        <lane id=":C1_4_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="41.50,31.50 41.06,31.56 40.75,31.75 40.56,32.06 40.50,32.50"/>
    </edge>
    <edge id=":C1_5" function="internal">
        <lane id=":C1_5_0" index="0" allow="custom1" speed="1.00" length="3.00" width="1.00" shape="41.50,31.50 38.50,31.50"/>
    </edge>
    <edge id=":C1_6" function="internal">
        <lane id=":C1_6_0" index="0" allow="custom1" speed="1.00" length="0.41" width="1.00" shape="41.50,31.50 41.15,31.30"/>
    </edge>
    <edge id=":C1_7" function="internal">
        <lane id=":C1_7_0" index="0" allow="custom1" speed="1.00" length="1.68" width="1.00" shape="41.50,31.50 40.38,30.75 40.23,30.46"/>
    </edge>
    <edge id=":C1_8" function="internal">
        <lane id=":C1_8_0" index="0" allow="custom1" speed="1.00" length="1.37" width="1.00" shape="41.50,30.50 40.92,30.67 40.62,31.12 40.59,31.35"/>
    </edge>
    <edge id=":C1_9" function="internal">
        <lane id=":C1_9_0" index="0" allow="custom1" speed="1.00" length="3.00" width="1.00" shape="41.50,30.50 38.50,30.50"/>
    </edge>
    <edge id=":C1_10" function="internal">
        <lane id=":C1_10_0" index="0" allow="custom1" speed="1.00" length="0.79" width="1.00" shape="41.50,30.50 40.77,30.20"/>
    </edge>
    <edge id=":C1_11" function="internal">
        <lane id=":C1_11_0" index="0" allow="custom1" speed="1.00" length="1.25" width="1.00" shape="41.50,30.50 41.12,30.25 41.00,30.00 41.12,29.75 41.32,29.62"/>
    </edge>
    <edge id=":C1_24" function="internal">
        <lane id=":C1_24_0" index="0" allow="custom1" speed="1.00" length="4.29" width="1.00" shape="41.15,31.30 40.77,31.08 40.12,30.06 39.67,28.75 39.50,27.50"/>
    </edge>
    <edge id=":C1_25" function="internal">
        <lane id=":C1_25_0" index="0" allow="custom1" speed="1.00" length="2.71" width="1.00" shape="40.23,30.46 40.00,30.00 40.38,29.25 41.50,28.50"/>
    </edge>
    <edge id=":C1_26" function="internal">
        <lane id=":C1_26_0" index="0" allow="custom1" speed="1.00" length="1.16" width="1.00" shape="40.59,31.35 40.52,31.77 40.50,32.50"/>
    </edge>
    <edge id=":C1_27" function="internal">
        <lane id=":C1_27_0" index="0" allow="custom1" speed="1.00" length="3.05" width="1.00" shape="40.77,30.20 40.12,29.45 39.67,28.48 39.50,27.50"/>
    </edge>
    <edge id=":C1_28" function="internal">
        <lane id=":C1_28_0" index="0" allow="custom1" speed="1.00" length="0.21" width="1.00" shape="41.32,29.62 41.50,29.50"/>
    </edge>
    <edge id=":C1_12" function="internal">
        <lane id=":C1_12_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="40.50,27.50 40.56,27.94 40.75,28.25 41.06,28.44 41.50,28.50"/>
    </edge>
    <edge id=":C1_13" function="internal">
        <lane id=":C1_13_0" index="0" allow="custom1" speed="1.00" length="5.00" width="1.00" shape="40.50,27.50 40.50,32.50"/>
    </edge>
    <edge id=":C1_14" function="internal">
        <lane id=":C1_14_0" index="0" allow="custom1" speed="1.00" length="3.85" width="1.00" shape="40.50,27.50 40.33,28.48 39.88,29.45 39.23,30.20 38.50,30.50"/>
    </edge>
    <edge id=":C1_15" function="internal">
        <lane id=":C1_15_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="40.50,27.50 40.25,27.88 40.00,28.00 39.75,27.88 39.50,27.50"/>
    </edge>
    <edge id=":C1_16" function="internal">
        <lane id=":C1_16_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="38.50,28.50 38.94,28.44 39.25,28.25 39.44,27.94 39.50,27.50"/>
    </edge>
    <edge id=":C1_17" function="internal">
        <lane id=":C1_17_0" index="0" allow="custom1" speed="1.00" length="3.00" width="1.00" shape="38.50,28.50 41.50,28.50"/>
    </edge>
    <edge id=":C1_18" function="internal">
        <lane id=":C1_18_0" index="0" allow="custom1" speed="1.00" length="0.41" width="1.00" shape="38.50,28.50 38.85,28.70"/>
    </edge>
    <edge id=":C1_19" function="internal">
        <lane id=":C1_19_0" index="0" allow="custom1" speed="1.00" length="1.68" width="1.00" shape="38.50,28.50 39.62,29.25 39.77,29.54"/>
    </edge>
    <edge id=":C1_20" function="internal">
        <lane id=":C1_20_0" index="0" allow="custom1" speed="1.00" length="1.37" width="1.00" shape="38.50,29.50 39.08,29.33 39.38,28.88 39.41,28.65"/>
    </edge>
    <edge id=":C1_21" function="internal">
        <lane id=":C1_21_0" index="0" allow="custom1" speed="1.00" length="3.00" width="1.00" shape="38.50,29.50 41.50,29.50"/>
    </edge>
    <edge id=":C1_22" function="internal">
        <lane id=":C1_22_0" index="0" allow="custom1" speed="1.00" length="0.79" width="1.00" shape="38.50,29.50 39.23,29.80"/>
    </edge>
    <edge id=":C1_23" function="internal">
        <lane id=":C1_23_0" index="0" allow="custom1" speed="1.00" length="1.25" width="1.00" shape="38.50,29.50 38.88,29.75 39.00,30.00 38.88,30.25 38.68,30.38"/>
    </edge>
    <edge id=":C1_29" function="internal">
        <lane id=":C1_29_0" index="0" allow="custom1" speed="1.00" length="4.29" width="1.00" shape="38.85,28.70 39.23,28.92 39.88,29.94 40.33,31.25 40.50,32.50"/>
    </edge>
    <edge id=":C1_30" function="internal">
        <lane id=":C1_30_0" index="0" allow="custom1" speed="1.00" length="2.71" width="1.00" shape="39.77,29.54 40.00,30.00 39.62,30.75 38.50,31.50"/>
    </edge>
    <edge id=":C1_31" function="internal">
        <lane id=":C1_31_0" index="0" allow="custom1" speed="1.00" length="1.16" width="1.00" shape="39.41,28.65 39.48,28.23 39.50,27.50"/>
    </edge>
    <edge id=":C1_32" function="internal">
        <lane id=":C1_32_0" index="0" allow="custom1" speed="1.00" length="3.05" width="1.00" shape="39.23,29.80 39.88,30.55 40.33,31.52 40.50,32.50"/>
    </edge>
    <edge id=":C1_33" function="internal">
        <lane id=":C1_33_0" index="0" allow="custom1" speed="1.00" length="0.21" width="1.00" shape="38.68,30.38 38.50,30.50"/>
    </edge>
    <edge id=":C2_0" function="internal">
        <lane id=":C2_0_0" index="0" allow="custom1" speed="1.00" length="2.00" width="1.00" shape="39.50,60.50 39.50,58.50"/>
    </edge>
    <edge id=":C2_1" function="internal">
        <lane id=":C2_1_0" index="0" allow="custom1" speed="1.00" length="1.37" width="1.00" shape="39.50,60.50 39.67,59.92 40.12,59.62 40.35,59.59"/>
    </edge>
    <edge id=":C2_2" function="internal">
        <lane id=":C2_2_0" index="0" allow="custom1" speed="1.00" length="1.25" width="1.00" shape="39.50,60.50 39.75,60.12 40.00,60.00 40.25,60.12 40.38,60.32"/>
    </edge>
    <edge id=":C2_9" function="internal">
        <lane id=":C2_9_0" index="0" allow="custom1" speed="1.00" length="1.16" width="1.00" shape="40.35,59.59 40.77,59.52 41.50,59.50"/>
    </edge>
    <edge id=":C2_10" function="internal">
        <lane id=":C2_10_0" index="0" allow="custom1" speed="1.00" length="0.21" width="1.00" shape="40.38,60.32 40.50,60.50"/>
    </edge>
    <edge id=":C2_3" function="internal">
        <lane id=":C2_3_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="40.50,58.50 40.56,58.94 40.75,59.25 41.06,59.44 41.50,59.50"/>
    </edge>
    <edge id=":C2_4" function="internal">
        <lane id=":C2_4_0" index="0" allow="custom1" speed="1.00" length="2.00" width="1.00" shape="40.50,58.50 40.50,60.50"/>
    </edge>
    <edge id=":C2_5" function="internal">
        <lane id=":C2_5_0" index="0" allow="custom1" speed="1.00" length="1.25" width="1.00" shape="40.50,58.50 40.25,58.88 40.00,59.00 39.75,58.88 39.62,58.68"/>
    </edge>
    <edge id=":C2_11" function="internal">
        <lane id=":C2_11_0" index="0" allow="custom1" speed="1.00" length="0.21" width="1.00" shape="39.62,58.68 39.50,58.50"/>
    </edge>
    <edge id=":C2_6" function="internal">
        <lane id=":C2_6_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="38.50,59.50 38.94,59.44 39.25,59.25 39.44,58.94 39.50,58.50"/>
    </edge>
    <edge id=":C2_7" function="internal">
        <lane id=":C2_7_0" index="0" allow="custom1" speed="1.00" length="3.00" width="1.00" shape="38.50,59.50 41.50,59.50"/>
    </edge>
    <edge id=":C2_8" function="internal">
        <lane id=":C2_8_0" index="0" allow="custom1" speed="1.00" length="2.53" width="1.00" shape="38.50,59.50 39.23,59.52 39.88,59.62 40.33,59.92 40.50,60.50"/>
    </edge>
    <edge id=":E0_0" function="internal">
        <lane id=":E0_0_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="109.50,1.50 109.44,1.06 109.25,0.75 108.94,0.56 108.50,0.50"/>
    </edge>
    <edge id=":E0_1" function="internal">
        <lane id=":E0_1_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="109.50,1.50 109.75,1.12 110.00,1.00 110.25,1.12 110.50,1.50"/>
    </edge>
    <edge id=":E1_0" function="internal">
        <lane id=":E1_0_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="109.50,32.50 109.44,32.06 109.25,31.75 108.94,31.56 108.50,31.50"/>
    </edge>
    <edge id=":E1_1" function="internal">
        <lane id=":E1_1_0" index="0" allow="custom1" speed="1.00" length="5.00" width="1.00" shape="109.50,32.50 109.50,27.50"/>
    </edge>
    <edge id=":E1_2" function="internal">
        <lane id=":E1_2_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="109.50,32.50 109.75,32.12 110.00,32.00 110.25,32.12 110.50,32.50"/>
    </edge>
    <edge id=":E1_3" function="internal">
        <lane id=":E1_3_0" index="0" allow="custom1" speed="1.00" length="5.00" width="1.00" shape="110.50,27.50 110.50,32.50"/>
    </edge>
    <edge id=":E1_4" function="internal">
        <lane id=":E1_4_0" index="0" allow="custom1" speed="1.00" length="4.06" width="1.00" shape="110.50,27.50 110.38,28.81 110.00,29.75 109.38,30.31 108.50,30.50"/>
    </edge>
    <edge id=":E1_5" function="internal">
        <lane id=":E1_5_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="110.50,27.50 110.25,27.88 110.00,28.00 109.75,27.88 109.50,27.50"/>
    </edge>
    <edge id=":E1_6" function="internal">
        <lane id=":E1_6_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="108.50,28.50 108.94,28.44 109.25,28.25 109.44,27.94 109.50,27.50"/>
    </edge>
    <edge id=":E1_7" function="internal">
        <lane id=":E1_7_0" index="0" allow="custom1" speed="1.00" length="4.95" width="1.00" shape="108.50,28.50 109.38,28.75 110.00,29.50 110.38,30.75 110.50,32.50"/>
    </edge>
    <edge id=":E1_8" function="internal">
        <lane id=":E1_8_0" index="0" allow="custom1" speed="1.00" length="4.38" width="1.00" shape="108.50,28.50 109.62,29.25 110.00,30.00 109.62,30.75 108.50,31.50"/>
    </edge>
    <edge id=":E1_9" function="internal">
        <lane id=":E1_9_0" index="0" allow="custom1" speed="1.00" length="2.53" width="1.00" shape="108.50,29.50 109.08,29.33 109.38,28.88 109.48,28.23 109.50,27.50"/>
    </edge>
    <edge id=":E1_10" function="internal">
        <lane id=":E1_10_0" index="0" allow="custom1" speed="1.00" length="4.06" width="1.00" shape="108.50,29.50 109.38,29.69 110.00,30.25 110.38,31.19 110.50,32.50"/>
    </edge>
    <edge id=":E1_11" function="internal">
        <lane id=":E1_11_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="108.50,29.50 108.88,29.75 109.00,30.00 108.88,30.25 108.50,30.50"/>
    </edge>
    <edge id=":E2_0" function="internal">
        <lane id=":E2_0_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="110.50,58.50 110.25,58.88 110.00,59.00"/>
    </edge>
    <edge id=":E2_2" function="internal">
        <lane id=":E2_2_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="110.00,59.00 109.75,58.88 109.50,58.50"/>
    </edge>
    <edge id=":E2_1" function="internal">
        <lane id=":E2_1_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="108.50,59.50 108.94,59.44 109.25,59.25 109.44,58.94 109.50,58.50"/>
    </edge>
    <edge id=":M1_0" function="internal">
        <lane id=":M1_0_0" index="0" allow="custom1" speed="1.00" length="4.19" width="1.00" shape="74.50,32.50 74.04,31.92 72.94,31.62 71.66,31.52 70.63,31.50"/>
    </edge>
    <edge id=":M1_1" function="internal">
        <lane id=":M1_1_0" index="0" allow="custom1" speed="1.00" length="6.39" width="1.00" shape="74.50,32.50 74.29,31.32 73.64,30.06 72.57,28.72 71.08,27.29"/>
    </edge>
    <edge id=":M1_2" function="internal">
        <lane id=":M1_2_0" index="0" allow="custom1" speed="1.00" length="4.06" width="1.00" shape="74.50,32.50 74.62,31.19 75.00,30.25 75.62,29.69 76.50,29.50"/>
    </edge>
    <edge id=":M1_3" function="internal">
        <lane id=":M1_3_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="74.50,32.50 74.75,32.12 75.00,32.00 75.25,32.12 75.50,32.50"/>
    </edge>
    <edge id=":M1_4" function="internal">
        <lane id=":M1_4_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="76.50,31.50 76.06,31.56 75.75,31.75 75.56,32.06 75.50,32.50"/>
    </edge>
    <edge id=":M1_5" function="internal">
        <lane id=":M1_5_0" index="0" allow="custom1" speed="1.00" length="5.87" width="1.00" shape="76.50,31.50 70.63,31.50"/>
    </edge>
    <edge id=":M1_6" function="internal">
        <lane id=":M1_6_0" index="0" allow="custom1" speed="1.00" length="0.59" width="1.00" shape="76.50,31.50 75.92,31.40"/>
    </edge>
    <edge id=":M1_7" function="internal">
        <lane id=":M1_7_0" index="0" allow="custom1" speed="1.00" length="1.68" width="1.00" shape="76.50,31.50 75.38,30.75 75.23,30.46"/>
    </edge>
    <edge id=":M1_8" function="internal">
        <lane id=":M1_8_0" index="0" allow="custom1" speed="1.00" length="1.37" width="1.00" shape="76.50,30.50 75.92,30.67 75.62,31.12 75.59,31.35"/>
    </edge>
    <edge id=":M1_9" function="internal">
        <lane id=":M1_9_0" index="0" allow="custom1" speed="1.00" length="5.87" width="1.00" shape="76.50,30.50 70.63,30.50"/>
    </edge>
    <edge id=":M1_10" function="internal">
        <lane id=":M1_10_0" index="0" allow="custom1" speed="1.00" length="0.93" width="1.00" shape="76.50,30.50 75.57,30.39"/>
    </edge>
    <edge id=":M1_11" function="internal">
        <lane id=":M1_11_0" index="0" allow="custom1" speed="1.00" length="1.25" width="1.00" shape="76.50,30.50 76.12,30.25 76.00,30.00 76.12,29.75 76.32,29.62"/>
    </edge>
    <edge id=":M1_24" function="internal">
        <lane id=":M1_24_0" index="0" allow="custom1" speed="1.00" length="6.60" width="1.00" shape="75.92,31.40 74.57,31.16 73.48,30.23 72.54,28.89 71.08,27.29"/>
    </edge>
    <edge id=":M1_25" function="internal">
        <lane id=":M1_25_0" index="0" allow="custom1" speed="1.00" length="2.71" width="1.00" shape="75.23,30.46 75.00,30.00 75.38,29.25 76.50,28.50"/>
    </edge>
    <edge id=":M1_26" function="internal">
        <lane id=":M1_26_0" index="0" allow="custom1" speed="1.00" length="1.16" width="1.00" shape="75.59,31.35 75.52,31.77 75.50,32.50"/>
    </edge>
    <edge id=":M1_27" function="internal">
        <lane id=":M1_27_0" index="0" allow="custom1" speed="1.00" length="5.62" width="1.00" shape="75.57,30.39 74.66,30.29 73.50,29.67 72.49,28.66 71.08,27.29"/>
    </edge>
    <edge id=":M1_28" function="internal">
        <lane id=":M1_28_0" index="0" allow="custom1" speed="1.00" length="0.21" width="1.00" shape="76.32,29.62 76.50,29.50"/>
    </edge>
    <edge id=":M1_12" function="internal">
        <lane id=":M1_12_0" index="0" allow="custom1" speed="1.00" length="5.35" width="1.00" shape="71.73,26.54 72.94,27.55 73.88,28.15 74.94,28.43 76.50,28.50"/>
    </edge>
    <edge id=":M1_13" function="internal">
        <lane id=":M1_13_0" index="0" allow="custom1" speed="1.00" length="7.25" width="1.00" shape="71.73,26.54 73.38,28.12 74.56,29.64 75.26,31.10 75.50,32.50"/>
    </edge>
    <edge id=":M1_14" function="internal">
        <lane id=":M1_14_0" index="0" allow="custom1" speed="1.00" length="7.11" width="1.00" shape="71.73,26.54 73.39,28.27 73.76,29.51 72.84,30.25 70.63,30.50"/>
    </edge>
    <edge id=":M1_15" function="internal">
        <lane id=":M1_15_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="71.73,26.54 71.85,26.97 71.78,27.24 71.52,27.35 71.08,27.29"/>
    </edge>
    <edge id=":M1_16" function="internal">
        <lane id=":M1_16_0" index="0" allow="custom1" speed="1.00" length="2.23" width="1.00" shape="70.63,28.50 71.35,28.42 71.67,28.20 71.58,27.82 71.08,27.29"/>
    </edge>
    <edge id=":M1_17" function="internal">
        <lane id=":M1_17_0" index="0" allow="custom1" speed="1.00" length="5.87" width="1.00" shape="70.63,28.50 76.50,28.50"/>
    </edge>
    <edge id=":M1_18" function="internal">
        <lane id=":M1_18_0" index="0" allow="custom1" speed="1.00" length="0.41" width="1.00" shape="70.63,28.50 71.03,28.58"/>
    </edge>
    <edge id=":M1_19" function="internal">
        <lane id=":M1_19_0" index="0" allow="custom1" speed="1.00" length="1.68" width="1.00" shape="70.63,28.50 71.76,29.25 71.90,29.54"/>
    </edge>
    <edge id=":M1_20" function="internal">
        <lane id=":M1_20_0" index="0" allow="custom1" speed="1.00" length="2.16" width="1.00" shape="70.63,29.50 71.79,29.36 72.25,28.95 72.13,28.60"/>
    </edge>
    <edge id=":M1_21" function="internal">
        <lane id=":M1_21_0" index="0" allow="custom1" speed="1.00" length="5.87" width="1.00" shape="70.63,29.50 76.50,29.50"/>
    </edge>
    <edge id=":M1_22" function="internal">
        <lane id=":M1_22_0" index="0" allow="custom1" speed="1.00" length="1.49" width="1.00" shape="70.63,29.50 72.10,29.74"/>
    </edge>
    <edge id=":M1_23" function="internal">
        <lane id=":M1_23_0" index="0" allow="custom1" speed="1.00" length="1.25" width="1.00" shape="70.63,29.50 71.01,29.75 71.13,30.00 71.01,30.25 70.81,30.38"/>
    </edge>
    <edge id=":M1_29" function="internal">
        <lane id=":M1_29_0" index="0" allow="custom1" speed="1.00" length="6.38" width="1.00" shape="71.03,28.58 72.28,28.84 73.85,29.75 75.03,31.03 75.50,32.50"/>
    </edge>
    <edge id=":M1_30" function="internal">
        <lane id=":M1_30_0" index="0" allow="custom1" speed="1.00" length="2.71" width="1.00" shape="71.90,29.54 72.13,30.00 71.76,30.75 70.63,31.50"/>
    </edge>
    <edge id=":M1_31" function="internal">
        <lane id=":M1_31_0" index="0" allow="custom1" speed="1.00" length="1.70" width="1.00" shape="72.13,28.60 72.01,28.26 71.08,27.29"/>
    </edge>
    <edge id=":M1_32" function="internal">
        <lane id=":M1_32_0" index="0" allow="custom1" speed="1.00" length="4.59" width="1.00" shape="72.10,29.74 72.20,29.76 73.78,30.44 75.01,31.40 75.50,32.50"/>
    </edge>
    <edge id=":M1_33" function="internal">
        <lane id=":M1_33_0" index="0" allow="custom1" speed="1.00" length="0.21" width="1.00" shape="70.81,30.38 70.63,30.50"/>
    </edge>
    <edge id=":T_0" function="internal">
        <lane id=":T_0_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="75.50,58.50 75.56,58.94 75.75,59.25 76.06,59.44 76.50,59.50"/>
    </edge>
    <edge id=":T_1" function="internal">
        <lane id=":T_1_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="75.50,58.50 75.25,58.88 75.00,59.00"/>
    </edge>
    <edge id=":T_4" function="internal">
        <lane id=":T_4_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="75.00,59.00 74.75,58.88 74.50,58.50"/>
    </edge>
    <edge id=":T_2" function="internal">
        <lane id=":T_2_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="73.50,59.50 73.94,59.44 74.25,59.25 74.44,58.94 74.50,58.50"/>
    </edge>
    <edge id=":T_3" function="internal">
        <lane id=":T_3_0" index="0" allow="custom1" speed="1.00" length="3.00" width="1.00" shape="73.50,59.50 76.50,59.50"/>
    </edge>
    <edge id=":W0_0" function="internal">
        <lane id=":W0_0_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="-0.50,1.50 -0.25,1.12 0.00,1.00"/>
    </edge>
    <edge id=":W0_2" function="internal">
        <lane id=":W0_2_0" index="0" allow="custom1" speed="1.00" length="0.73" width="1.00" shape="0.00,1.00 0.25,1.12 0.50,1.50"/>
    </edge>
    <edge id=":W0_1" function="internal">
        <lane id=":W0_1_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="1.50,0.50 1.06,0.56 0.75,0.75 0.56,1.06 0.50,1.50"/>
    </edge>
    <edge id=":W1_0" function="internal">
        <lane id=":W1_0_0" index="0" allow="custom1" speed="1.00" length="5.00" width="1.00" shape="-0.50,32.50 -0.50,27.50"/>
    </edge>
    <edge id=":W1_1" function="internal">
        <lane id=":W1_1_0" index="0" allow="custom1" speed="1.00" length="4.06" width="1.00" shape="-0.50,32.50 -0.38,31.19 0.00,30.25 0.62,29.69 1.50,29.50"/>
    </edge>
    <edge id=":W1_2" function="internal">
        <lane id=":W1_2_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="-0.50,32.50 -0.25,32.12 0.00,32.00 0.25,32.12 0.50,32.50"/>
    </edge>
    <edge id=":W1_3" function="internal">
        <lane id=":W1_3_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="1.50,31.50 1.06,31.56 0.75,31.75 0.56,32.06 0.50,32.50"/>
    </edge>
    <edge id=":W1_4" function="internal">
        <lane id=":W1_4_0" index="0" allow="custom1" speed="1.00" length="4.95" width="1.00" shape="1.50,31.50 0.62,31.25 0.00,30.50 -0.38,29.25 -0.50,27.50"/>
    </edge>
    <edge id=":W1_5" function="internal">
        <lane id=":W1_5_0" index="0" allow="custom1" speed="1.00" length="4.38" width="1.00" shape="1.50,31.50 0.38,30.75 0.00,30.00 0.38,29.25 1.50,28.50"/>
    </edge>
    <edge id=":W1_6" function="internal">
        <lane id=":W1_6_0" index="0" allow="custom1" speed="1.00" length="2.53" width="1.00" shape="1.50,30.50 0.92,30.67 0.62,31.12 0.52,31.77 0.50,32.50"/>
    </edge>
    <edge id=":W1_7" function="internal">
        <lane id=":W1_7_0" index="0" allow="custom1" speed="1.00" length="4.06" width="1.00" shape="1.50,30.50 0.62,30.31 0.00,29.75 -0.38,28.81 -0.50,27.50"/>
    </edge>
    <edge id=":W1_8" function="internal">
        <lane id=":W1_8_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="1.50,30.50 1.12,30.25 1.00,30.00 1.12,29.75 1.50,29.50"/>
    </edge>
    <edge id=":W1_9" function="internal">
        <lane id=":W1_9_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="0.50,27.50 0.56,27.94 0.75,28.25 1.06,28.44 1.50,28.50"/>
    </edge>
    <edge id=":W1_10" function="internal">
        <lane id=":W1_10_0" index="0" allow="custom1" speed="1.00" length="5.00" width="1.00" shape="0.50,27.50 0.50,32.50"/>
    </edge>
    <edge id=":W1_11" function="internal">
        <lane id=":W1_11_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="0.50,27.50 0.25,27.88 0.00,28.00 -0.25,27.88 -0.50,27.50"/>
    </edge>
    <edge id=":W2_0" function="internal">
        <lane id=":W2_0_0" index="0" allow="custom1" speed="1.00" length="1.61" width="1.00" shape="0.50,58.50 0.56,58.94 0.75,59.25 1.06,59.44 1.50,59.50"/>
    </edge>
    <edge id=":W2_1" function="internal">
        <lane id=":W2_1_0" index="0" allow="custom1" speed="1.00" length="1.46" width="1.00" shape="0.50,58.50 0.25,58.88 0.00,59.00 -0.25,58.88 -0.50,58.50"/>
    </edge>

    <edge id="BAYC2" from="BAY" to="C2" priority="-1">
        <lane id="BAYC2_0" index="0" allow="custom1" speed="1.00" length="24.50" width="1.00" shape="39.50,85.00 39.50,60.50"/>
    </edge>
    <edge id="C0C1" from="C0" to="C1" priority="-1">
        <lane id="C0C1_0" index="0" allow="custom1" speed="1.00" length="24.83" width="1.00" shape="40.50,2.67 40.50,27.50"/>
    </edge>
    <edge id="C0M1" from="C0" to="M1" priority="-1">
        <lane id="C0M1_0" index="0" allow="custom1" speed="1.00" length="38.15" width="1.00" shape="42.76,1.71 71.73,26.54"/>
    </edge>
    <edge id="C0W0" from="C0" to="W0" priority="-1">
        <lane id="C0W0_0" index="0" allow="custom1" speed="1.00" length="37.00" width="1.00" shape="38.50,0.50 1.50,0.50"/>
    </edge>
    <edge id="C1C0" from="C1" to="C0" priority="-1">
        <lane id="C1C0_0" index="0" allow="custom1" speed="1.00" length="24.83" width="1.00" shape="39.50,27.50 39.50,2.67"/>
    </edge>
    <edge id="C1C2" from="C1" to="C2" priority="-1">
        <lane id="C1C2_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="40.50,32.50 40.50,58.50"/>
    </edge>
    <edge id="C1M1" from="C1" to="M1" priority="-1">
        <lane id="C1M1_0" index="0" allow="custom1" speed="1.00" length="29.13" width="1.00" shape="41.50,28.50 70.63,28.50"/>
        <lane id="C1M1_1" index="1" allow="custom1" speed="1.00" length="29.13" width="1.00" shape="41.50,29.50 70.63,29.50"/>
    </edge>
    <edge id="C1W1" from="C1" to="W1" priority="-1">
        <lane id="C1W1_0" index="0" allow="custom1" speed="1.00" length="37.00" width="1.00" shape="38.50,31.50 1.50,31.50"/>
        <lane id="C1W1_1" index="1" allow="custom1" speed="1.00" length="37.00" width="1.00" shape="38.50,30.50 1.50,30.50"/>
    </edge>
    <edge id="C2BAY" from="C2" to="BAY" priority="-1">
        <lane id="C2BAY_0" index="0" allow="custom1" speed="1.00" length="24.50" width="1.00" shape="40.50,60.50 40.50,85.00"/>
    </edge>
    <edge id="C2C1" from="C2" to="C1" priority="-1">
        <lane id="C2C1_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="39.50,58.50 39.50,32.50"/>
    </edge>
    <edge id="C2T" from="C2" to="T" priority="-1">
        <lane id="C2T_0" index="0" allow="custom1" speed="1.00" length="32.00" width="1.00" shape="41.50,59.50 73.50,59.50"/>
    </edge>
    <edge id="E0C0" from="E0" to="C0" priority="-1">
        <lane id="E0C0_0" index="0" allow="custom1" speed="1.00" length="65.30" width="1.00" shape="108.50,0.50 43.20,0.50"/>
    </edge>
    <edge id="E0E1" from="E0" to="E1" priority="-1">
        <lane id="E0E1_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="110.50,1.50 110.50,27.50"/>
    </edge>
    <edge id="E1E0" from="E1" to="E0" priority="-1">
        <lane id="E1E0_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="109.50,27.50 109.50,1.50"/>
    </edge>
    <edge id="E1E2" from="E1" to="E2" priority="-1">
        <lane id="E1E2_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="110.50,32.50 110.50,58.50"/>
    </edge>
    <edge id="E1M1" from="E1" to="M1" priority="-1">
        <lane id="E1M1_0" index="0" allow="custom1" speed="1.00" length="32.00" width="1.00" shape="108.50,31.50 76.50,31.50"/>
        <lane id="E1M1_1" index="1" allow="custom1" speed="1.00" length="32.00" width="1.00" shape="108.50,30.50 76.50,30.50"/>
    </edge>
    <edge id="E2E1" from="E2" to="E1" priority="-1">
        <lane id="E2E1_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="109.50,58.50 109.50,32.50"/>
    </edge>
    <edge id="M1C0" from="M1" to="C0" priority="-1">
        <lane id="M1C0_0" index="0" allow="custom1" speed="1.00" length="38.15" width="1.00" shape="71.08,27.29 42.11,2.46"/>
    </edge>
    <edge id="M1C1" from="M1" to="C1" priority="-1">
        <lane id="M1C1_0" index="0" allow="custom1" speed="1.00" length="29.13" width="1.00" shape="70.63,31.50 41.50,31.50"/>
        <lane id="M1C1_1" index="1" allow="custom1" speed="1.00" length="29.13" width="1.00" shape="70.63,30.50 41.50,30.50"/>
    </edge>
    <edge id="M1E1" from="M1" to="E1" priority="-1">
        <lane id="M1E1_0" index="0" allow="custom1" speed="1.00" length="32.00" width="1.00" shape="76.50,28.50 108.50,28.50"/>
        <lane id="M1E1_1" index="1" allow="custom1" speed="1.00" length="32.00" width="1.00" shape="76.50,29.50 108.50,29.50"/>
    </edge>
    <edge id="M1T" from="M1" to="T" priority="-1">
        <lane id="M1T_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="75.50,32.50 75.50,58.50"/>
    </edge>
    <edge id="TE2" from="T" to="E2" priority="-1">
        <lane id="TE2_0" index="0" allow="custom1" speed="1.00" length="32.00" width="1.00" shape="76.50,59.50 108.50,59.50"/>
    </edge>
    <edge id="TM1" from="T" to="M1" priority="-1">
        <lane id="TM1_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="74.50,58.50 74.50,32.50"/>
    </edge>
    <edge id="W0W1" from="W0" to="W1" priority="-1">
        <lane id="W0W1_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="0.50,1.50 0.50,27.50"/>
    </edge>
    <edge id="W1C1" from="W1" to="C1" priority="-1">
        <lane id="W1C1_0" index="0" allow="custom1" speed="1.00" length="37.00" width="1.00" shape="1.50,28.50 38.50,28.50"/>
        <lane id="W1C1_1" index="1" allow="custom1" speed="1.00" length="37.00" width="1.00" shape="1.50,29.50 38.50,29.50"/>
    </edge>
    <edge id="W1W0" from="W1" to="W0" priority="-1">
        <lane id="W1W0_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="-0.50,27.50 -0.50,1.50"/>
    </edge>
    <edge id="W1W2" from="W1" to="W2" priority="-1">
        <lane id="W1W2_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="0.50,32.50 0.50,58.50"/>
    </edge>
    <edge id="W2C2" from="W2" to="C2" priority="-1">
        <lane id="W2C2_0" index="0" allow="custom1" speed="1.00" length="37.00" width="1.00" shape="1.50,59.50 38.50,59.50"/>
    </edge>
    <edge id="W2W1" from="W2" to="W1" priority="-1">
        <lane id="W2W1_0" index="0" allow="custom1" speed="1.00" length="26.00" width="1.00" shape="-0.50,58.50 -0.50,32.50"/>
    </edge>

    <junction id="BAY" type="priority" x="40.00" y="85.00" incLanes="C2BAY_0" intLanes=":BAY_0_0" shape="40.00,85.00 41.00,85.00 40.00,85.00">
        <request index="0" response="0" foes="0" cont="0"/>
    </junction>
    <junction id="C0" type="priority" x="40.00" y="0.00" incLanes="C1C0_0 M1C0_0 E0C0_0" intLanes=":C0_0_0 :C0_9_0 :C0_10_0 :C0_3_0 :C0_4_0 :C0_5_0 :C0_6_0 :C0_7_0 :C0_8_0" shape="39.00,2.67 41.00,2.67 41.78,2.84 43.08,1.33 43.20,1.00 43.20,0.00 38.50,0.00 38.50,1.00" radius="0.50">
        <request index="0" response="000000000" foes="100010000" cont="0"/>
        <request index="1" response="011000000" foes="011110000" cont="1"/>
        <request index="2" response="010001000" foes="010001000" cont="1"/>
        <request index="3" response="010000000" foes="010000100" cont="0"/>
        <request index="4" response="110000011" foes="110000011" cont="0"/>
        <request index="5" response="001000010" foes="001000010" cont="0"/>
        <request index="6" response="000000000" foes="000100010" cont="0"/>
        <request index="7" response="000000000" foes="000011110" cont="0"/>
        <request index="8" response="000000001" foes="000010001" cont="0"/>
    </junction>
    <junction id="C1" type="priority" x="40.00" y="30.00" incLanes="C2C1_0 M1C1_0 M1C1_1 C0C1_0 W1C1_0 W1C1_1" intLanes=":C1_0_0 :C1_1_0 :C1_2_0 :C1_3_0 :C1_4_0 :C1_5_0 :C1_24_0 :C1_25_0 :C1_26_0 :C1_9_0 :C1_27_0 :C1_28_0 :C1_12_0 :C1_13_0 :C1_14_0 :C1_15_0 :C1_16_0 :C1_17_0 :C1_29_0 :C1_30_0 :C1_31_0 :C1_21_0 :C1_32_0 :C1_33_0" shape="39.00,32.50 41.00,32.50 41.50,32.00 41.50,28.00 41.00,27.50 39.00,27.50 38.50,28.00 38.50,32.00" radius="0.50">
        <request index="0"  response="000000000000001000100000" foes="100010000000001000100000" cont="0"/>
        <request index="1"  response="011101110000011001100000" foes="011101111100011001100000" cont="0"/>
        <request index="2"  response="011001100010011001100000" foes="011001100110111011100000" cont="0"/>
        <request index="3"  response="010001000010000100010000" foes="010001000010000100010000" cont="0"/>
        <request index="4"  response="000000000000000000000000" foes="010001000010000100001000" cont="0"/>
        <request index="5"  response="000000000000000000000000" foes="110011000110000100000111" cont="0"/>
        <request index="6"  response="011101110000011000000000" foes="011101111110011100000110" cont="1"/>
        <request index="7"  response="001000100001000000000100" foes="001000100001000000000100" cont="1"/>
        <request index="8"  response="000000000000000001110000" foes="010001000010000001111000" cont="1"/>
        <request index="9"  response="000000000000000000000000" foes="110011000110000001000111" cont="0"/>
        <request index="10" response="011101110000000000000000" foes="011101111110000001000110" cont="1"/>
        <request index="11" response="001000100001000000000100" foes="001000100001000000000100" cont="1"/>
        <request index="12" response="001000100000000000000000" foes="001000100000100010000000" cont="0"/>
        <request index="13" response="011001100000011101110000" foes="011001100000011101111100" cont="0"/>
        <request index="14" response="011001100000011001100110" foes="111011100000011001100110" cont="0"/>
        <request index="15" response="000100010000010001000010" foes="000100010000010001000010" cont="0"/>
        <request index="16" response="000000000000000000000000" foes="000100001000010001000010" cont="0"/>
        <request index="17" response="000000000000000000000000" foes="000100000111110011000110" cont="0"/>
        <request index="18" response="011000000000001100110000" foes="011100000110011101111110" cont="1"/>
        <request index="19" response="000000000100001000100001" foes="000000000100001000100001" cont="1"/>
        <request index="20" response="000001110000000000000000" foes="000001111000010001000010" cont="1"/>
        <request index="21" response="000000000000000000000000" foes="000001000111110011000110" cont="0"/>
        <request index="22" response="000000000000001100110000" foes="000001000110011101111110" cont="1"/>
        <request index="23" response="000000000100001000100001" foes="000000000100001000100001" cont="1"/>
    </junction>
    <junction id="C2" type="priority" x="40.00" y="60.00" incLanes="BAYC2_0 C1C2_0 W2C2_0" intLanes=":C2_0_0 :C2_9_0 :C2_10_0 :C2_3_0 :C2_4_0 :C2_11_0 :C2_6_0 :C2_7_0 :C2_8_0" shape="39.00,60.50 41.00,60.50 41.50,60.00 41.50,59.00 41.00,58.50 39.00,58.50 38.50,59.00 38.50,60.00" radius="0.50">
        <request index="0" response="000000000" foes="111100000" cont="0"/>
        <request index="1" response="000011000" foes="110011000" cont="1"/>
        <request index="2" response="100010000" foes="100010000" cont="1"/>
        <request index="3" response="000000000" foes="010000010" cont="0"/>
        <request index="4" response="000000000" foes="110000110" cont="0"/>
        <request index="5" response="001000001" foes="001000001" cont="1"/>
        <request index="6" response="000000001" foes="000100001" cont="0"/>
        <request index="7" response="000011011" foes="000011011" cont="0"/>
        <request index="8" response="000010011" foes="000010111" cont="0"/>
    </junction>
    <junction id="E0" type="priority" x="110.00" y="0.00" incLanes="E1E0_0" intLanes=":E0_0_0 :E0_1_0" shape="109.00,1.50 111.00,1.50 108.50,0.00 108.50,1.00" radius="0.50">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>
    <junction id="E1" type="priority" x="110.00" y="30.00" incLanes="E2E1_0 E0E1_0 M1E1_0 M1E1_1" intLanes=":E1_0_0 :E1_1_0 :E1_2_0 :E1_3_0 :E1_4_0 :E1_5_0 :E1_6_0 :E1_7_0 :E1_8_0 :E1_9_0 :E1_10_0 :E1_11_0" shape="109.00,32.50 111.00,32.50 111.00,27.50 109.00,27.50 108.50,28.00 108.50,32.00" radius="0.50">
        <request index="0"  response="000000000000" foes="100100000000" cont="0"/>
        <request index="1"  response="011011000000" foes="011011110000" cont="0"/>
        <request index="2"  response="010010001000" foes="010010001000" cont="0"/>
        <request index="3"  response="010010000000" foes="010010000100" cont="0"/>
        <request index="4"  response="010010000010" foes="110110000010" cont="0"/>
        <request index="5"  response="001001000010" foes="001001000010" cont="0"/>
        <request index="6"  response="000000000000" foes="001000100010" cont="0"/>
        <request index="7"  response="010000000000" foes="011000011110" cont="0"/>
        <request index="8"  response="000000010001" foes="000000010001" cont="0"/>
        <request index="9"  response="000011000000" foes="000011100010" cont="0"/>
        <request index="10" response="000000000000" foes="000010011110" cont="0"/>
        <request index="11" response="000000010001" foes="000000010001" cont="0"/>
    </junction>
    <junction id="E2" type="priority" x="110.00" y="60.00" incLanes="E1E2_0 TE2_0" intLanes=":E2_2_0 :E2_1_0" shape="111.00,58.50 109.00,58.50 108.50,59.00 108.50,60.00" radius="0.50">
        <request index="0" response="10" foes="10" cont="1"/>
        <request index="1" response="00" foes="01" cont="0"/>
    </junction>
    <junction id="M1" type="priority" x="75.00" y="30.00" incLanes="TM1_0 E1M1_0 E1M1_1 C0M1_0 C1M1_0 C1M1_1" intLanes=":M1_0_0 :M1_1_0 :M1_2_0 :M1_3_0 :M1_4_0 :M1_5_0 :M1_24_0 :M1_25_0 :M1_26_0 :M1_9_0 :M1_27_0 :M1_28_0 :M1_12_0 :M1_13_0 :M1_14_0 :M1_15_0 :M1_16_0 :M1_17_0 :M1_29_0 :M1_30_0 :M1_31_0 :M1_21_0 :M1_32_0 :M1_33_0" shape="74.00,32.50 76.00,32.50 76.50,32.00 76.50,28.00 72.05,26.16 70.75,27.67 70.63,28.00 70.63,32.00" radius="0.50">
        <request index="0"  response="000000000000001000100000" foes="100010000000001000100000" cont="0"/>
        <request index="1"  response="011101110000011001100000" foes="011101111100011001100000" cont="0"/>
        <request index="2"  response="011001100010011001100000" foes="011001100010111011100000" cont="0"/>
        <request index="3"  response="010001000010000100010000" foes="010001000010000100010000" cont="0"/>
        <request index="4"  response="000000000000000000000000" foes="010001000010000100001000" cont="0"/>
        <request index="5"  response="000000000000000000000000" foes="110011000110000100000111" cont="0"/>
        <request index="6"  response="001100110000011000000000" foes="011101111110011100000110" cont="1"/>
        <request index="7"  response="001000100001000000000100" foes="001000100001000000000100" cont="1"/>
        <request index="8"  response="000000000000000001110000" foes="010001000010000001111000" cont="1"/>
        <request index="9"  response="000000000000000000000000" foes="110011000110000001000111" cont="0"/>
        <request index="10" response="001100110000000000000000" foes="011101111110000001000110" cont="1"/>
        <request index="11" response="001000100001000000000100" foes="001000100001000000000100" cont="1"/>
        <request index="12" response="001000100000000000000000" foes="001000100000100010000000" cont="0"/>
        <request index="13" response="011001100000011101110000" foes="011001100000011101111100" cont="0"/>
        <request index="14" response="011001100000011001100010" foes="111011100000011001100010" cont="0"/>
        <request index="15" response="000100010000010001000010" foes="000100010000010001000010" cont="0"/>
        <request index="16" response="000000000000000000000000" foes="000100001000010001000010" cont="0"/>
        <request index="17" response="000000000000000000000000" foes="000100000111110011000110" cont="0"/>
        <request index="18" response="011000000000011101110000" foes="011100000110011101111110" cont="1"/>
        <request index="19" response="000000000100001000100001" foes="000000000100001000100001" cont="1"/>
        <request index="20" response="000001110000000000000000" foes="000001111000010001000010" cont="1"/>
        <request index="21" response="000000000000000000000000" foes="000001000111110011000110" cont="0"/>
        <request index="22" response="000000000000011101110000" foes="000001000110011101111110" cont="1"/>
        <request index="23" response="000000000100001000100001" foes="000000000100001000100001" cont="1"/>
    </junction>
    <junction id="T" type="priority" x="75.00" y="60.00" incLanes="M1T_0 C2T_0" intLanes=":T_0_0 :T_4_0 :T_2_0 :T_3_0" shape="76.50,60.00 76.50,59.00 76.00,58.50 74.00,58.50 73.50,59.00 73.50,60.00" radius="0.50">
        <request index="0" response="0000" foes="1000" cont="0"/>
        <request index="1" response="0100" foes="0100" cont="1"/>
        <request index="2" response="0000" foes="0010" cont="0"/>
        <request index="3" response="0001" foes="0001" cont="0"/>
    </junction>
    <junction id="W0" type="priority" x="0.00" y="0.00" incLanes="W1W0_0 C0W0_0" intLanes=":W0_2_0 :W0_1_0" shape="-1.00,1.50 1.00,1.50 1.50,1.00 1.50,0.00" radius="0.50">
        <request index="0" response="10" foes="10" cont="1"/>
        <request index="1" response="00" foes="01" cont="0"/>
    </junction>
    <junction id="W1" type="priority" x="0.00" y="30.00" incLanes="W2W1_0 C1W1_0 C1W1_1 W0W1_0" intLanes=":W1_0_0 :W1_1_0 :W1_2_0 :W1_3_0 :W1_4_0 :W1_5_0 :W1_6_0 :W1_7_0 :W1_8_0 :W1_9_0 :W1_10_0 :W1_11_0" shape="-1.00,32.50 1.00,32.50 1.50,32.00 1.50,28.00 1.00,27.50 -1.00,27.50" radius="0.50">
        <request index="0"  response="000010010000" foes="100010010000" cont="0"/>
        <request index="1"  response="010010010000" foes="010110110000" cont="0"/>
        <request index="2"  response="010001001000" foes="010001001000" cont="0"/>
        <request index="3"  response="000000000000" foes="010001000100" cont="0"/>
        <request index="4"  response="000010000000" foes="110011000011" cont="0"/>
        <request index="5"  response="001000000010" foes="001000000010" cont="0"/>
        <request index="6"  response="000000011000" foes="010000011100" cont="0"/>
        <request index="7"  response="000000000000" foes="110000010011" cont="0"/>
        <request index="8"  response="001000000010" foes="001000000010" cont="0"/>
        <request index="9"  response="000000000000" foes="000100100000" cont="0"/>
        <request index="10" response="000011011000" foes="000011011110" cont="0"/>
        <request index="11" response="000010010001" foes="000010010001" cont="0"/>
    </junction>
    <junction id="W2" type="priority" x="0.00" y="60.00" incLanes="W1W2_0" intLanes=":W2_0_0 :W2_1_0" shape="1.50,60.00 1.50,59.00 1.00,58.50 -1.00,58.50" radius="0.50">
        <request index="0" response="00" foes="00" cont="0"/>
        <request index="1" response="00" foes="00" cont="0"/>
    </junction>

    <junction id=":C0_9_0" type="internal" x="39.55" y="2.28" incLanes=":C0_1_0 E0C0_0" intLanes=":C0_4_0 :C0_5_0 :C0_6_0 :C0_7_0"/>
    <junction id=":C0_10_0" type="internal" x="40.00" y="2.17" incLanes=":C0_2_0 E0C0_0 M1C0_0" intLanes=":C0_3_0 :C0_7_0"/>
    <junction id=":C1_24_0" type="internal" x="41.15" y="31.30" incLanes=":C1_6_0 :C1_18_0 :C1_22_0 W1C1_0 W1C1_1" intLanes=":C1_29_0 :C1_32_0 :C1_1_0 :C1_2_0 :C1_9_0 :C1_10_0 :C1_13_0 :C1_14_0 :C1_15_0 :C1_16_0 :C1_17_0 :C1_18_0 :C1_20_0 :C1_21_0 :C1_22_0"/>
    <junction id=":C1_25_0" type="internal" x="40.23" y="30.46" incLanes=":C1_7_0 C0C1_0 C2C1_0 W1C1_0 W1C1_1" intLanes=":C1_2_0 :C1_12_0 :C1_17_0 :C1_21_0"/>
    <junction id=":C1_26_0" type="internal" x="40.59" y="31.35" incLanes=":C1_8_0 M1C1_0" intLanes=":C1_3_0 :C1_4_0 :C1_5_0 :C1_6_0 :C1_13_0 :C1_18_0 :C1_22_0"/>
    <junction id=":C1_27_0" type="internal" x="40.77" y="30.20" incLanes=":C1_10_0 :C1_18_0 W1C1_0 W1C1_1" intLanes=":C1_29_0 :C1_1_0 :C1_2_0 :C1_6_0 :C1_13_0 :C1_14_0 :C1_15_0 :C1_16_0 :C1_17_0 :C1_18_0 :C1_20_0 :C1_21_0"/>
    <junction id=":C1_28_0" type="internal" x="41.32" y="29.62" incLanes=":C1_11_0 C0C1_0 C2C1_0 W1C1_0 W1C1_1" intLanes=":C1_2_0 :C1_12_0 :C1_17_0 :C1_21_0"/>
    <junction id=":C1_29_0" type="internal" x="38.85" y="28.70" incLanes=":C1_18_0 M1C1_0 M1C1_1" intLanes=":C1_1_0 :C1_2_0 :C1_3_0 :C1_4_0 :C1_5_0 :C1_6_0 :C1_8_0 :C1_9_0 :C1_10_0 :C1_13_0 :C1_14_0 :C1_21_0 :C1_22_0"/>
    <junction id=":C1_30_0" type="internal" x="39.77" y="29.54" incLanes=":C1_19_0 C0C1_0 C2C1_0 M1C1_0 M1C1_1" intLanes=":C1_0_0 :C1_5_0 :C1_9_0 :C1_14_0"/>
    <junction id=":C1_31_0" type="internal" x="39.41" y="28.65" incLanes=":C1_20_0 W1C1_0" intLanes=":C1_1_0 :C1_6_0 :C1_10_0 :C1_15_0 :C1_16_0 :C1_17_0 :C1_18_0"/>
    <junction id=":C1_32_0" type="internal" x="39.23" y="29.80" incLanes=":C1_22_0 M1C1_0 M1C1_1" intLanes=":C1_1_0 :C1_2_0 :C1_3_0 :C1_4_0 :C1_5_0 :C1_6_0 :C1_8_0 :C1_9_0 :C1_13_0 :C1_14_0 :C1_18_0"/>
    <junction id=":C1_33_0" type="internal" x="38.68" y="30.38" incLanes=":C1_23_0 C0C1_0 C2C1_0 M1C1_0 M1C1_1" intLanes=":C1_0_0 :C1_5_0 :C1_9_0 :C1_14_0"/>
    <junction id=":C2_9_0" type="internal" x="40.35" y="59.59" incLanes=":C2_1_0 C1C2_0" intLanes=":C2_3_0 :C2_4_0 :C2_7_0 :C2_8_0"/>
    <junction id=":C2_10_0" type="internal" x="40.38" y="60.32" incLanes=":C2_2_0 C1C2_0 W2C2_0" intLanes=":C2_4_0 :C2_8_0"/>
    <junction id=":C2_11_0" type="internal" x="39.62" y="58.68" incLanes=":C2_5_0 BAYC2_0 W2C2_0" intLanes=":C2_0_0 :C2_6_0"/>
    <junction id=":E2_2_0" type="internal" x="110.00" y="59.00" incLanes=":E2_0_0 TE2_0" intLanes=":E2_1_0"/>
    <junction id=":M1_24_0" type="internal" x="75.92" y="31.40" incLanes=":M1_6_0 C1M1_0 C1M1_1" intLanes=":M1_1_0 :M1_2_0 :M1_9_0 :M1_10_0 :M1_13_0 :M1_14_0 :M1_15_0 :M1_16_0 :M1_17_0 :M1_18_0 :M1_20_0 :M1_21_0 :M1_22_0"/>
    <junction id=":M1_25_0" type="internal" x="75.23" y="30.46" incLanes=":M1_7_0 C0M1_0 C1M1_0 C1M1_1 TM1_0" intLanes=":M1_2_0 :M1_12_0 :M1_17_0 :M1_21_0"/>
    <junction id=":M1_26_0" type="internal" x="75.59" y="31.35" incLanes=":M1_8_0 E1M1_0" intLanes=":M1_3_0 :M1_4_0 :M1_5_0 :M1_6_0 :M1_13_0 :M1_18_0 :M1_22_0"/>
    <junction id=":M1_27_0" type="internal" x="75.57" y="30.39" incLanes=":M1_10_0 C1M1_0 C1M1_1" intLanes=":M1_1_0 :M1_2_0 :M1_6_0 :M1_13_0 :M1_14_0 :M1_15_0 :M1_16_0 :M1_17_0 :M1_18_0 :M1_20_0 :M1_21_0"/>
    <junction id=":M1_28_0" type="internal" x="76.32" y="29.62" incLanes=":M1_11_0 C0M1_0 C1M1_0 C1M1_1 TM1_0" intLanes=":M1_2_0 :M1_12_0 :M1_17_0 :M1_21_0"/>
    <junction id=":M1_29_0" type="internal" x="71.03" y="28.58" incLanes=":M1_18_0 :M1_10_0 :M1_6_0 E1M1_0 E1M1_1" intLanes=":M1_27_0 :M1_24_0 :M1_1_0 :M1_2_0 :M1_3_0 :M1_4_0 :M1_5_0 :M1_6_0 :M1_8_0 :M1_9_0 :M1_10_0 :M1_13_0 :M1_14_0 :M1_21_0 :M1_22_0"/>
    <junction id=":M1_30_0" type="internal" x="71.90" y="29.54" incLanes=":M1_19_0 C0M1_0 E1M1_0 E1M1_1 TM1_0" intLanes=":M1_0_0 :M1_5_0 :M1_9_0 :M1_14_0"/>
    <junction id=":M1_31_0" type="internal" x="72.13" y="28.60" incLanes=":M1_20_0 C1M1_0" intLanes=":M1_1_0 :M1_6_0 :M1_10_0 :M1_15_0 :M1_16_0 :M1_17_0 :M1_18_0"/>
    <junction id=":M1_32_0" type="internal" x="72.10" y="29.74" incLanes=":M1_22_0 :M1_6_0 E1M1_0 E1M1_1" intLanes=":M1_24_0 :M1_1_0 :M1_2_0 :M1_3_0 :M1_4_0 :M1_5_0 :M1_6_0 :M1_8_0 :M1_9_0 :M1_13_0 :M1_14_0 :M1_18_0"/>
    <junction id=":M1_33_0" type="internal" x="70.81" y="30.38" incLanes=":M1_23_0 C0M1_0 E1M1_0 E1M1_1 TM1_0" intLanes=":M1_0_0 :M1_5_0 :M1_9_0 :M1_14_0"/>
    <junction id=":T_4_0" type="internal" x="75.00" y="59.00" incLanes=":T_1_0 C2T_0" intLanes=":T_2_0"/>
    <junction id=":W0_2_0" type="internal" x="0.00" y="1.00" incLanes=":W0_0_0 C0W0_0" intLanes=":W0_1_0"/>

    <connection from="BAYC2" to="C2C1" fromLane="0" toLane="0" via=":C2_0_0" dir="s" state="M"/>
    <connection from="BAYC2" to="C2T" fromLane="0" toLane="0" via=":C2_1_0" dir="l" state="m"/>
    <connection from="BAYC2" to="C2BAY" fromLane="0" toLane="0" via=":C2_2_0" dir="t" state="m"/>
    <connection from="C0C1" to="C1M1" fromLane="0" toLane="0" via=":C1_12_0" dir="r" state="m"/>
    <connection from="C0C1" to="C1C2" fromLane="0" toLane="0" via=":C1_13_0" dir="s" state="m"/>
    <connection from="C0C1" to="C1W1" fromLane="0" toLane="1" via=":C1_14_0" dir="l" state="m"/>
    <connection from="C0C1" to="C1C0" fromLane="0" toLane="0" via=":C1_15_0" dir="t" state="m"/>
    <connection from="C0M1" to="M1E1" fromLane="0" toLane="0" via=":M1_12_0" dir="s" state="m"/>
    <connection from="C0M1" to="M1T" fromLane="0" toLane="0" via=":M1_13_0" dir="L" state="m"/>
    <connection from="C0M1" to="M1C1" fromLane="0" toLane="1" via=":M1_14_0" dir="l" state="m"/>
    <connection from="C0M1" to="M1C0" fromLane="0" toLane="0" via=":M1_15_0" dir="t" state="m"/>
    <connection from="C0W0" to="W0W1" fromLane="0" toLane="0" via=":W0_1_0" dir="r" state="M"/>
    <connection from="C1C0" to="C0W0" fromLane="0" toLane="0" via=":C0_0_0" dir="r" state="M"/>
    <connection from="C1C0" to="C0M1" fromLane="0" toLane="0" via=":C0_1_0" dir="l" state="m"/>
    <connection from="C1C0" to="C0C1" fromLane="0" toLane="0" via=":C0_2_0" dir="t" state="m"/>
    <connection from="C1C2" to="C2T" fromLane="0" toLane="0" via=":C2_3_0" dir="r" state="M"/>
    <connection from="C1C2" to="C2BAY" fromLane="0" toLane="0" via=":C2_4_0" dir="s" state="M"/>
    <connection from="C1C2" to="C2C1" fromLane="0" toLane="0" via=":C2_5_0" dir="t" state="m"/>
    <connection from="C1M1" to="M1C0" fromLane="0" toLane="0" via=":M1_16_0" dir="r" state="M"/>
    <connection from="C1M1" to="M1E1" fromLane="0" toLane="0" via=":M1_17_0" dir="s" state="M"/>
    <connection from="C1M1" to="M1T" fromLane="0" toLane="0" via=":M1_18_0" dir="l" state="m"/>
    <connection from="C1M1" to="M1C1" fromLane="0" toLane="0" via=":M1_19_0" dir="t" state="m"/>
    <connection from="C1M1" to="M1C0" fromLane="1" toLane="0" via=":M1_20_0" dir="r" state="m"/>
    <connection from="C1M1" to="M1E1" fromLane="1" toLane="1" via=":M1_21_0" dir="s" state="M"/>
    <connection from="C1M1" to="M1T" fromLane="1" toLane="0" via=":M1_22_0" dir="l" state="m"/>
    <connection from="C1M1" to="M1C1" fromLane="1" toLane="1" via=":M1_23_0" dir="t" state="m"/>
    <connection from="C1W1" to="W1W2" fromLane="0" toLane="0" via=":W1_3_0" dir="r" state="M"/>
    <connection from="C1W1" to="W1W0" fromLane="0" toLane="0" via=":W1_4_0" dir="l" state="m"/>
    <connection from="C1W1" to="W1C1" fromLane="0" toLane="0" via=":W1_5_0" dir="t" state="m"/>
    <connection from="C1W1" to="W1W2" fromLane="1" toLane="0" via=":W1_6_0" dir="r" state="m"/>
    <connection from="C1W1" to="W1W0" fromLane="1" toLane="0" via=":W1_7_0" dir="l" state="M"/>
    <connection from="C1W1" to="W1C1" fromLane="1" toLane="1" via=":W1_8_0" dir="t" state="m"/>
    <connection from="C2BAY" to="BAYC2" fromLane="0" toLane="0" via=":BAY_0_0" dir="t" state="M"/>
    <connection from="C2C1" to="C1W1" fromLane="0" toLane="0" via=":C1_0_0" dir="r" state="m"/>
    <connection from="C2C1" to="C1C0" fromLane="0" toLane="0" via=":C1_1_0" dir="s" state="m"/>
    <connection from="C2C1" to="C1M1" fromLane="0" toLane="1" via=":C1_2_0" dir="l" state="m"/>
    <connection from="C2C1" to="C1C2" fromLane="0" toLane="0" via=":C1_3_0" dir="t" state="m"/>
    <connection from="C2T" to="TM1" fromLane="0" toLane="0" via=":T_2_0" dir="r" state="M"/>
    <connection from="C2T" to="TE2" fromLane="0" toLane="0" via=":T_3_0" dir="s" state="m"/>
    <connection from="E0C0" to="C0M1" fromLane="0" toLane="0" via=":C0_6_0" dir="r" state="M"/>
    <connection from="E0C0" to="C0C1" fromLane="0" toLane="0" via=":C0_7_0" dir="R" state="M"/>
    <connection from="E0C0" to="C0W0" fromLane="0" toLane="0" via=":C0_8_0" dir="s" state="m"/>
    <connection from="E0E1" to="E1E2" fromLane="0" toLane="0" via=":E1_3_0" dir="s" state="m"/>
    <connection from="E0E1" to="E1M1" fromLane="0" toLane="1" via=":E1_4_0" dir="l" state="m"/>
    <connection from="E0E1" to="E1E0" fromLane="0" toLane="0" via=":E1_5_0" dir="t" state="m"/>
    <connection from="E1E0" to="E0C0" fromLane="0" toLane="0" via=":E0_0_0" dir="r" state="M"/>
    <connection from="E1E0" to="E0E1" fromLane="0" toLane="0" via=":E0_1_0" dir="t" state="M"/>
    <connection from="E1E2" to="E2E1" fromLane="0" toLane="0" via=":E2_0_0" dir="t" state="m"/>
    <connection from="E1M1" to="M1T" fromLane="0" toLane="0" via=":M1_4_0" dir="r" state="M"/>
    <connection from="E1M1" to="M1C1" fromLane="0" toLane="0" via=":M1_5_0" dir="s" state="M"/>
    <connection from="E1M1" to="M1C0" fromLane="0" toLane="0" via=":M1_6_0" dir="L" state="m"/>
    <connection from="E1M1" to="M1E1" fromLane="0" toLane="0" via=":M1_7_0" dir="t" state="m"/>
    <connection from="E1M1" to="M1T" fromLane="1" toLane="0" via=":M1_8_0" dir="r" state="m"/>
    <connection from="E1M1" to="M1C1" fromLane="1" toLane="1" via=":M1_9_0" dir="s" state="M"/>
    <connection from="E1M1" to="M1C0" fromLane="1" toLane="0" via=":M1_10_0" dir="L" state="m"/>
    <connection from="E1M1" to="M1E1" fromLane="1" toLane="1" via=":M1_11_0" dir="t" state="m"/>
    <connection from="E2E1" to="E1M1" fromLane="0" toLane="0" via=":E1_0_0" dir="r" state="M"/>
    <connection from="E2E1" to="E1E0" fromLane="0" toLane="0" via=":E1_1_0" dir="s" state="m"/>
    <connection from="E2E1" to="E1E2" fromLane="0" toLane="0" via=":E1_2_0" dir="t" state="m"/>
    <connection from="M1C0" to="C0C1" fromLane="0" toLane="0" via=":C0_3_0" dir="r" state="m"/>
    <connection from="M1C0" to="C0W0" fromLane="0" toLane="0" via=":C0_4_0" dir="s" state="m"/>
    <connection from="M1C0" to="C0M1" fromLane="0" toLane="0" via=":C0_5_0" dir="t" state="m"/>
    <connection from="M1C1" to="C1C2" fromLane="0" toLane="0" via=":C1_4_0" dir="r" state="M"/>
    <connection from="M1C1" to="C1W1" fromLane="0" toLane="0" via=":C1_5_0" dir="s" state="M"/>
    <connection from="M1C1" to="C1C0" fromLane="0" toLane="0" via=":C1_6_0" dir="l" state="m"/>
    <connection from="M1C1" to="C1M1" fromLane="0" toLane="0" via=":C1_7_0" dir="t" state="m"/>
    <connection from="M1C1" to="C1C2" fromLane="1" toLane="0" via=":C1_8_0" dir="r" state="m"/>
    <connection from="M1C1" to="C1W1" fromLane="1" toLane="1" via=":C1_9_0" dir="s" state="M"/>
    <connection from="M1C1" to="C1C0" fromLane="1" toLane="0" via=":C1_10_0" dir="l" state="m"/>
    <connection from="M1C1" to="C1M1" fromLane="1" toLane="1" via=":C1_11_0" dir="t" state="m"/>
    <connection from="M1E1" to="E1E0" fromLane="0" toLane="0" via=":E1_6_0" dir="r" state="M"/>
    <connection from="M1E1" to="E1E2" fromLane="0" toLane="0" via=":E1_7_0" dir="l" state="m"/>
    <connection from="M1E1" to="E1M1" fromLane="0" toLane="0" via=":E1_8_0" dir="t" state="m"/>
    <connection from="M1E1" to="E1E0" fromLane="1" toLane="0" via=":E1_9_0" dir="r" state="m"/>
    <connection from="M1E1" to="E1E2" fromLane="1" toLane="0" via=":E1_10_0" dir="l" state="M"/>
    <connection from="M1E1" to="E1M1" fromLane="1" toLane="1" via=":E1_11_0" dir="t" state="m"/>
    <connection from="M1T" to="TE2" fromLane="0" toLane="0" via=":T_0_0" dir="r" state="M"/>
    <connection from="M1T" to="TM1" fromLane="0" toLane="0" via=":T_1_0" dir="t" state="m"/>
    <connection from="TE2" to="E2E1" fromLane="0" toLane="0" via=":E2_1_0" dir="r" state="M"/>
    <connection from="TM1" to="M1C1" fromLane="0" toLane="0" via=":M1_0_0" dir="r" state="m"/>
    <connection from="TM1" to="M1C0" fromLane="0" toLane="0" via=":M1_1_0" dir="R" state="m"/>
    <connection from="TM1" to="M1E1" fromLane="0" toLane="1" via=":M1_2_0" dir="l" state="m"/>
    <connection from="TM1" to="M1T" fromLane="0" toLane="0" via=":M1_3_0" dir="t" state="m"/>
    <connection from="W0W1" to="W1C1" fromLane="0" toLane="0" via=":W1_9_0" dir="r" state="M"/>
    <connection from="W0W1" to="W1W2" fromLane="0" toLane="0" via=":W1_10_0" dir="s" state="m"/>
    <connection from="W0W1" to="W1W0" fromLane="0" toLane="0" via=":W1_11_0" dir="t" state="m"/>
    <connection from="W1C1" to="C1C0" fromLane="0" toLane="0" via=":C1_16_0" dir="r" state="M"/>
    <connection from="W1C1" to="C1M1" fromLane="0" toLane="0" via=":C1_17_0" dir="s" state="M"/>
    <connection from="W1C1" to="C1C2" fromLane="0" toLane="0" via=":C1_18_0" dir="l" state="m"/>
    <connection from="W1C1" to="C1W1" fromLane="0" toLane="0" via=":C1_19_0" dir="t" state="m"/>
    <connection from="W1C1" to="C1C0" fromLane="1" toLane="0" via=":C1_20_0" dir="r" state="m"/>
    <connection from="W1C1" to="C1M1" fromLane="1" toLane="1" via=":C1_21_0" dir="s" state="M"/>
    <connection from="W1C1" to="C1C2" fromLane="1" toLane="0" via=":C1_22_0" dir="l" state="m"/>
    <connection from="W1C1" to="C1W1" fromLane="1" toLane="1" via=":C1_23_0" dir="t" state="m"/>
    <connection from="W1W0" to="W0W1" fromLane="0" toLane="0" via=":W0_0_0" dir="t" state="m"/>
    <connection from="W1W2" to="W2C2" fromLane="0" toLane="0" via=":W2_0_0" dir="r" state="M"/>
    <connection from="W1W2" to="W2W1" fromLane="0" toLane="0" via=":W2_1_0" dir="t" state="M"/>
    <connection from="W2C2" to="C2C1" fromLane="0" toLane="0" via=":C2_6_0" dir="r" state="m"/>
    <connection from="W2C2" to="C2T" fromLane="0" toLane="0" via=":C2_7_0" dir="s" state="m"/>
    <connection from="W2C2" to="C2BAY" fromLane="0" toLane="0" via=":C2_8_0" dir="l" state="m"/>
    <connection from="W2W1" to="W1W0" fromLane="0" toLane="0" via=":W1_0_0" dir="s" state="m"/>
    <connection from="W2W1" to="W1C1" fromLane="0" toLane="1" via=":W1_1_0" dir="l" state="m"/>
    <connection from="W2W1" to="W1W2" fromLane="0" toLane="0" via=":W1_2_0" dir="t" state="m"/>

    <connection from=":BAY_0" to="BAYC2" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C0_0" to="C0W0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C0_1" to="C0M1" fromLane="0" toLane="0" via=":C0_9_0" dir="l" state="m"/>
    <connection from=":C0_9" to="C0M1" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C0_2" to="C0C1" fromLane="0" toLane="0" via=":C0_10_0" dir="t" state="m"/>
    <connection from=":C0_10" to="C0C1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C0_3" to="C0C1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C0_4" to="C0W0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C0_5" to="C0M1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C0_6" to="C0M1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C0_7" to="C0C1" fromLane="0" toLane="0" dir="R" state="M"/>
    <connection from=":C0_8" to="C0W0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C1_0" to="C1W1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C1_1" to="C1C0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C1_2" to="C1M1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C1_3" to="C1C2" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C1_4" to="C1C2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C1_5" to="C1W1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C1_6" to="C1C0" fromLane="0" toLane="0" via=":C1_24_0" dir="l" state="m"/>
    <connection from=":C1_24" to="C1C0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C1_7" to="C1M1" fromLane="0" toLane="0" via=":C1_25_0" dir="t" state="m"/>
    <connection from=":C1_25" to="C1M1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C1_8" to="C1C2" fromLane="0" toLane="0" via=":C1_26_0" dir="r" state="m"/>
    <connection from=":C1_26" to="C1C2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C1_9" to="C1W1" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":C1_10" to="C1C0" fromLane="0" toLane="0" via=":C1_27_0" dir="l" state="m"/>
    <connection from=":C1_27" to="C1C0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C1_11" to="C1M1" fromLane="0" toLane="1" via=":C1_28_0" dir="t" state="m"/>
    <connection from=":C1_28" to="C1M1" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":C1_12" to="C1M1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C1_13" to="C1C2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C1_14" to="C1W1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":C1_15" to="C1C0" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C1_16" to="C1C0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C1_17" to="C1M1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C1_18" to="C1C2" fromLane="0" toLane="0" via=":C1_29_0" dir="l" state="m"/>
    <connection from=":C1_29" to="C1C2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C1_19" to="C1W1" fromLane="0" toLane="0" via=":C1_30_0" dir="t" state="m"/>
    <connection from=":C1_30" to="C1W1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C1_20" to="C1C0" fromLane="0" toLane="0" via=":C1_31_0" dir="r" state="m"/>
    <connection from=":C1_31" to="C1C0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C1_21" to="C1M1" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":C1_22" to="C1C2" fromLane="0" toLane="0" via=":C1_32_0" dir="l" state="m"/>
    <connection from=":C1_32" to="C1C2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C1_23" to="C1W1" fromLane="0" toLane="1" via=":C1_33_0" dir="t" state="m"/>
    <connection from=":C1_33" to="C1W1" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":C2_0" to="C2C1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C2_1" to="C2T" fromLane="0" toLane="0" via=":C2_9_0" dir="l" state="m"/>
    <connection from=":C2_9" to="C2T" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":C2_2" to="C2BAY" fromLane="0" toLane="0" via=":C2_10_0" dir="t" state="m"/>
    <connection from=":C2_10" to="C2BAY" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C2_3" to="C2T" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C2_4" to="C2BAY" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C2_5" to="C2C1" fromLane="0" toLane="0" via=":C2_11_0" dir="t" state="m"/>
    <connection from=":C2_11" to="C2C1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":C2_6" to="C2C1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":C2_7" to="C2T" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":C2_8" to="C2BAY" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":E0_0" to="E0C0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E0_1" to="E0E1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":E1_0" to="E1M1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E1_1" to="E1E0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":E1_2" to="E1E2" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":E1_3" to="E1E2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":E1_4" to="E1M1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":E1_5" to="E1E0" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":E1_6" to="E1E0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E1_7" to="E1E2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":E1_8" to="E1M1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":E1_9" to="E1E0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":E1_10" to="E1E2" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":E1_11" to="E1M1" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":E2_0" to="E2E1" fromLane="0" toLane="0" via=":E2_2_0" dir="t" state="m"/>
    <connection from=":E2_2" to="E2E1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":E2_1" to="E2E1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":M1_0" to="M1C1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":M1_1" to="M1C0" fromLane="0" toLane="0" dir="R" state="M"/>
    <connection from=":M1_2" to="M1E1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":M1_3" to="M1T" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":M1_4" to="M1T" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":M1_5" to="M1C1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":M1_6" to="M1C0" fromLane="0" toLane="0" via=":M1_24_0" dir="L" state="m"/>
    <connection from=":M1_24" to="M1C0" fromLane="0" toLane="0" dir="L" state="M"/>
    <connection from=":M1_7" to="M1E1" fromLane="0" toLane="0" via=":M1_25_0" dir="t" state="m"/>
    <connection from=":M1_25" to="M1E1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":M1_8" to="M1T" fromLane="0" toLane="0" via=":M1_26_0" dir="r" state="m"/>
    <connection from=":M1_26" to="M1T" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":M1_9" to="M1C1" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":M1_10" to="M1C0" fromLane="0" toLane="0" via=":M1_27_0" dir="L" state="m"/>
    <connection from=":M1_27" to="M1C0" fromLane="0" toLane="0" dir="L" state="M"/>
    <connection from=":M1_11" to="M1E1" fromLane="0" toLane="1" via=":M1_28_0" dir="t" state="m"/>
    <connection from=":M1_28" to="M1E1" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":M1_12" to="M1E1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":M1_13" to="M1T" fromLane="0" toLane="0" dir="L" state="M"/>
    <connection from=":M1_14" to="M1C1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":M1_15" to="M1C0" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":M1_16" to="M1C0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":M1_17" to="M1E1" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":M1_18" to="M1T" fromLane="0" toLane="0" via=":M1_29_0" dir="l" state="m"/>
    <connection from=":M1_29" to="M1T" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":M1_19" to="M1C1" fromLane="0" toLane="0" via=":M1_30_0" dir="t" state="m"/>
    <connection from=":M1_30" to="M1C1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":M1_20" to="M1C0" fromLane="0" toLane="0" via=":M1_31_0" dir="r" state="m"/>
    <connection from=":M1_31" to="M1C0" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":M1_21" to="M1E1" fromLane="0" toLane="1" dir="s" state="M"/>
    <connection from=":M1_22" to="M1T" fromLane="0" toLane="0" via=":M1_32_0" dir="l" state="m"/>
    <connection from=":M1_32" to="M1T" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":M1_23" to="M1C1" fromLane="0" toLane="1" via=":M1_33_0" dir="t" state="m"/>
    <connection from=":M1_33" to="M1C1" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":T_0" to="TE2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":T_1" to="TM1" fromLane="0" toLane="0" via=":T_4_0" dir="t" state="m"/>
    <connection from=":T_4" to="TM1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":T_2" to="TM1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":T_3" to="TE2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":W0_0" to="W0W1" fromLane="0" toLane="0" via=":W0_2_0" dir="t" state="m"/>
    <connection from=":W0_2" to="W0W1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":W0_1" to="W0W1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":W1_0" to="W1W0" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":W1_1" to="W1C1" fromLane="0" toLane="1" dir="l" state="M"/>
    <connection from=":W1_2" to="W1W2" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":W1_3" to="W1W2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":W1_4" to="W1W0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":W1_5" to="W1C1" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":W1_6" to="W1W2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":W1_7" to="W1W0" fromLane="0" toLane="0" dir="l" state="M"/>
    <connection from=":W1_8" to="W1C1" fromLane="0" toLane="1" dir="t" state="M"/>
    <connection from=":W1_9" to="W1C1" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":W1_10" to="W1W2" fromLane="0" toLane="0" dir="s" state="M"/>
    <connection from=":W1_11" to="W1W0" fromLane="0" toLane="0" dir="t" state="M"/>
    <connection from=":W2_0" to="W2C2" fromLane="0" toLane="0" dir="r" state="M"/>
    <connection from=":W2_1" to="W2W1" fromLane="0" toLane="0" dir="t" state="M"/>

</net>
