# Can anything touch a dimer's rod without touching one of its two spheres?
# The rod is the segment between the two centres (s apart), a cylinder of radius r_rod < r.
# A sphere of radius r_o touching the rod's surface at axial distance t from the nearest centre
# has its centre r_rod + r_o from the axis, so sqrt(t^2 + (r_rod + r_o)^2) from that centre:
# it overlaps the member sphere unless that exceeds r + r_o, i.e. t > t_min with
#     t_min = sqrt((r + r_o)^2 - (r_rod + r_o)^2).
# The most exposed point is the middle, t = s/2: the rod can be touched alone iff s/2 > t_min,
# i.e. s > s_min = 2 t_min. The plate and the side wall (planes, the cylinder R >> r) meet a
# horizontal or vertical dimer's spheres first: a plane touches the rod alone only if
# r_rod >= r, never.
# Run: python3 rod_exposure.py   (SI; d = 3.2 mm lower spheres, 4.76 mm tracer, play 1.6 mm)
import math
r = 1.6e-3
for name, r_o in (("lower sphere", 1.6e-3), ("tracer", 2.38e-3)):
    for r_rod in (0.25e-3, 0.5e-3, 0.75e-3, 1.0e-3):
        s_min = 2.0 * math.sqrt((r + r_o) ** 2 - (r_rod + r_o) ** 2)
        verdict = "never within the play (s <= 4.8 mm)" if s_min >= 4.8e-3 else "only for s > %.2f mm" % (s_min * 1e3)
        print("%-12s rod diameter %.1f mm: s_min = %.3f mm, touched alone %s" % (name, 2e3 * r_rod, 1e3 * s_min, verdict))
