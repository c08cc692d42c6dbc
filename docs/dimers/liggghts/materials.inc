# Shared by the decks here (LIGGGHTS 3.8.0, Debian): two atom types, 1 = steel sphere (d = 3.2 mm,
# 7900 kg/m^3), 2 = the plate; s46's lower-plate coefficients k_n = 2.5e6 N/m, gamma_n = 9.395 N s/m,
# k_t = 2/7 k_n, gamma_t = 2/7 gamma_n; friction ${mu}, limitForce ${lf}, time step ${dt} (s).
neighbor 3.2e-4 bin
neigh_modify delay 0
fix m1 all property/global kn peratomtypepair 2 2.5e6 2.5e6 2.5e6 2.5e6
fix m2 all property/global kt peratomtypepair 2 7.14e5 7.14e5 7.14e5 7.14e5
fix m3 all property/global gamman_abs peratomtypepair 2 9.395 9.395 9.395 9.395
fix m4 all property/global gammat_abs peratomtypepair 2 2.684 2.684 2.684 2.684
fix m5 all property/global coefficientFriction peratomtypepair 2 ${mu} ${mu} ${mu} ${mu}
pair_style gran model hooke/stiffness tangential history absolute_damping on limitForce ${lf}
pair_coeff * *
timestep ${dt}
