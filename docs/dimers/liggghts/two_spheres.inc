# Two free steel spheres d = 3.2 mm, ids 1 and 2 (groups a1, a2), centres at (-${half}, 0, 1.7 mm) and
# (+${half}, 0, 1.7 mm): no plate, no gravity unless a deck adds them.
include box.inc
create_atoms 1 single -${half} 0 1.7e-3 units box
create_atoms 1 single ${half} 0 1.7e-3 units box
set atom 1 diameter 3.2e-3 density 7900
set atom 2 diameter 3.2e-3 density 7900
group a1 id 1
group a2 id 2
