<?xml version="1.0"?>
<!-- jsblin-prop: a fixed-pitch three-blade propeller for jsblin-turboprop (written for
     jsblin's tests; not a real propeller). Fixed pitch keeps a pitch governor's dynamics
     out of the test of the turboprop's first frame. -->
<propeller name="jsblin-prop">
  <ixx> 6.0 </ixx>
  <diameter unit="IN"> 100.0 </diameter>
  <numblades> 3 </numblades>
  <gearratio> 1.0 </gearratio>
  <table name="C_THRUST" type="internal">
    <tableData>
      0.0   0.140
      0.5   0.120
      1.0   0.070
      1.5   0.000
    </tableData>
  </table>
  <table name="C_POWER" type="internal">
    <tableData>
      0.0   0.100
      0.5   0.095
      1.0   0.075
      1.5   0.030
    </tableData>
  </table>
</propeller>
