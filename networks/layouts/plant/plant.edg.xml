<!-- The plant floor's aisles: the top (eastbound) and bottom (westbound) aisles are one-way,
     the middle aisle has two lanes each way, C0-M1 is a diagonal, C2-BAY a dead-end bay. -->
<edges>
  <!-- one-way perimeter -->
  <edge id="W2C2" from="W2" to="C2" numLanes="1"/>
  <edge id="C2T" from="C2" to="T" numLanes="1"/>
  <edge id="TE2" from="T" to="E2" numLanes="1"/>
  <edge id="E0C0" from="E0" to="C0" numLanes="1"/>
  <edge id="C0W0" from="C0" to="W0" numLanes="1"/>
  <!-- two-way cross aisles -->
  <edge id="W0W1" from="W0" to="W1" numLanes="1"/>
  <edge id="W1W0" from="W1" to="W0" numLanes="1"/>
  <edge id="W1W2" from="W1" to="W2" numLanes="1"/>
  <edge id="W2W1" from="W2" to="W1" numLanes="1"/>
  <edge id="C0C1" from="C0" to="C1" numLanes="1"/>
  <edge id="C1C0" from="C1" to="C0" numLanes="1"/>
  <edge id="C1C2" from="C1" to="C2" numLanes="1"/>
  <edge id="C2C1" from="C2" to="C1" numLanes="1"/>
  <edge id="E0E1" from="E0" to="E1" numLanes="1"/>
  <edge id="E1E0" from="E1" to="E0" numLanes="1"/>
  <edge id="E1E2" from="E1" to="E2" numLanes="1"/>
  <edge id="E2E1" from="E2" to="E1" numLanes="1"/>
  <edge id="M1T" from="M1" to="T" numLanes="1"/>
  <edge id="TM1" from="T" to="M1" numLanes="1"/>
  <!-- the middle aisle, two lanes each way -->
  <edge id="W1C1" from="W1" to="C1" numLanes="2"/>
  <edge id="C1W1" from="C1" to="W1" numLanes="2"/>
  <edge id="C1M1" from="C1" to="M1" numLanes="2"/>
  <edge id="M1C1" from="M1" to="C1" numLanes="2"/>
  <edge id="M1E1" from="M1" to="E1" numLanes="2"/>
  <edge id="E1M1" from="E1" to="M1" numLanes="2"/>
  <!-- the diagonal and the dead-end bay -->
  <edge id="C0M1" from="C0" to="M1" numLanes="1"/>
  <edge id="M1C0" from="M1" to="C0" numLanes="1"/>
  <edge id="C2BAY" from="C2" to="BAY" numLanes="1"/>
  <edge id="BAYC2" from="BAY" to="C2" numLanes="1"/>
</edges>
