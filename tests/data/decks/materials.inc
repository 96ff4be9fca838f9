# material tables for one atom type, read with include
fix pY all property/global youngsModulus peratomtype 8.0e6
fix pNu all property/global poissonsRatio peratomtype 0.28
fix pE all property/global coefficientRestitution peratomtypepair 1 0.55
fix pMu all property/global coefficientFriction peratomtypepair 1 0.45
fix pRf all property/global coefficientRollingFriction peratomtypepair 1 0.12
fix pRd all property/global coefficientRollingViscousDamping peratomtypepair 1 0.25
fix pK all property/global rollingStiffness scalar 2.25
