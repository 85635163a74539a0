<!-- The two-lane middle aisle: every lane leads to every exit, so a robot's lane never
     limits its turn (the grid layouts' rule). netconvert makes the other connections. -->
<connections>
  <connection from="W1C1" to="C1C0" fromLane="0" toLane="0"/>
  <connection from="W1C1" to="C1C0" fromLane="1" toLane="0"/>
  <connection from="W1C1" to="C1C2" fromLane="0" toLane="0"/>
  <connection from="W1C1" to="C1C2" fromLane="1" toLane="0"/>
  <connection from="W1C1" to="C1M1" fromLane="0" toLane="0"/>
  <connection from="W1C1" to="C1M1" fromLane="1" toLane="1"/>
  <connection from="W1C1" to="C1W1" fromLane="0" toLane="0"/>
  <connection from="W1C1" to="C1W1" fromLane="1" toLane="1"/>
  <connection from="C1W1" to="W1W0" fromLane="0" toLane="0"/>
  <connection from="C1W1" to="W1W0" fromLane="1" toLane="0"/>
  <connection from="C1W1" to="W1W2" fromLane="0" toLane="0"/>
  <connection from="C1W1" to="W1W2" fromLane="1" toLane="0"/>
  <connection from="C1W1" to="W1C1" fromLane="0" toLane="0"/>
  <connection from="C1W1" to="W1C1" fromLane="1" toLane="1"/>
  <connection from="C1M1" to="M1E1" fromLane="0" toLane="0"/>
  <connection from="C1M1" to="M1E1" fromLane="1" toLane="1"/>
  <connection from="C1M1" to="M1C0" fromLane="0" toLane="0"/>
  <connection from="C1M1" to="M1C0" fromLane="1" toLane="0"/>
  <connection from="C1M1" to="M1T" fromLane="0" toLane="0"/>
  <connection from="C1M1" to="M1T" fromLane="1" toLane="0"/>
  <connection from="C1M1" to="M1C1" fromLane="0" toLane="0"/>
  <connection from="C1M1" to="M1C1" fromLane="1" toLane="1"/>
  <connection from="M1C1" to="C1C0" fromLane="0" toLane="0"/>
  <connection from="M1C1" to="C1C0" fromLane="1" toLane="0"/>
  <connection from="M1C1" to="C1C2" fromLane="0" toLane="0"/>
  <connection from="M1C1" to="C1C2" fromLane="1" toLane="0"/>
  <connection from="M1C1" to="C1W1" fromLane="0" toLane="0"/>
  <connection from="M1C1" to="C1W1" fromLane="1" toLane="1"/>
  <connection from="M1C1" to="C1M1" fromLane="0" toLane="0"/>
  <connection from="M1C1" to="C1M1" fromLane="1" toLane="1"/>
  <connection from="M1E1" to="E1E0" fromLane="0" toLane="0"/>
  <connection from="M1E1" to="E1E0" fromLane="1" toLane="0"/>
  <connection from="M1E1" to="E1E2" fromLane="0" toLane="0"/>
  <connection from="M1E1" to="E1E2" fromLane="1" toLane="0"/>
  <connection from="M1E1" to="E1M1" fromLane="0" toLane="0"/>
  <connection from="M1E1" to="E1M1" fromLane="1" toLane="1"/>
  <connection from="E1M1" to="M1C1" fromLane="0" toLane="0"/>
  <connection from="E1M1" to="M1C1" fromLane="1" toLane="1"/>
  <connection from="E1M1" to="M1C0" fromLane="0" toLane="0"/>
  <connection from="E1M1" to="M1C0" fromLane="1" toLane="0"/>
  <connection from="E1M1" to="M1T" fromLane="0" toLane="0"/>
  <connection from="E1M1" to="M1T" fromLane="1" toLane="0"/>
  <connection from="E1M1" to="M1E1" fromLane="0" toLane="0"/>
  <connection from="E1M1" to="M1E1" fromLane="1" toLane="1"/>
</connections>
