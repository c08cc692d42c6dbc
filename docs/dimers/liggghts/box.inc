# A granular box for the decks here: SI units, 20 mm x 20 mm x 15 mm, plate plane at z = 0.
atom_style granular
atom_modify map array
boundary f f f
newton off
communicate single vel yes
units si
region box block -0.01 0.01 -0.01 0.01 -0.005 0.01 units box
create_box 2 box
