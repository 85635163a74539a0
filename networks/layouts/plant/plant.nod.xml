<!-- The plant floor's junctions (m). Built into ../plant.net.xml by `python -m networks.plant`. -->
<nodes>
  <node id="W0" x="0" y="0" type="priority"/>
  <node id="W1" x="0" y="30" type="priority"/>
  <node id="W2" x="0" y="60" type="priority"/>
  <node id="C0" x="40" y="0" type="priority"/>
  <node id="C1" x="40" y="30" type="priority"/>
  <node id="C2" x="40" y="60" type="priority"/>
  <node id="M1" x="75" y="30" type="priority"/>
  <node id="T" x="75" y="60" type="priority"/>
  <node id="E0" x="110" y="0" type="priority"/>
  <node id="E1" x="110" y="30" type="priority"/>
  <node id="E2" x="110" y="60" type="priority"/>
  <node id="BAY" x="40" y="85" type="dead_end"/>
</nodes>
