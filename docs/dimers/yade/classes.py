# YADE 2023.02a: which classes for a rod or a tether this build has, and NewtonIntegrator's defaults.
# Run: nice -n 10 yade -n -j1 -x classes.py
import sys
import yade.wrapper as w
for name in ("Clump", "GridNode", "GridConnection", "Ig2_Sphere_GridConnection_ScGridCoGeom",
             "Law2_ScGridCoGeom_FrictPhys_CundallStrack", "Law2_ScGridCoGeom_CohFrictPhys_CundallStrack",
             "Law2_ScGridCoGeom_ViscElPhys_Basic",
             "WireMat", "Ip2_WireMat_WireMat_WirePhys", "Law2_ScGeom_WirePhys_WirePM", "Cylinder",
             "ChainedCylinder", "PyRunner"):
    print("%s: %s" % (name, "present" if hasattr(w, name) else "absent"))
n = NewtonIntegrator()
print("NewtonIntegrator.exactAsphericalRot default:", n.exactAsphericalRot, "damping default:", n.damping)
sys.exit(0)
