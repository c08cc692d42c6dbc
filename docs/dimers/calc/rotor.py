# Closed form of the torque-free axisymmetric rigid rotor (a dimer: I1 = I2 = I_perp, I3 = I_axial).
# The axis e3 precesses about the fixed L at Omega = |L| / I_perp; |L|, E constant.
import math
def rot(v, k, a):  # Rodrigues: rotate v about unit k by a
    c, s = math.cos(a), math.sin(a)
    kv = sum(x*y for x, y in zip(k, v)); kxv = (k[1]*v[2]-k[2]*v[1], k[2]*v[0]-k[0]*v[2], k[0]*v[1]-k[1]*v[0])
    return tuple(v[i]*c + kxv[i]*s + k[i]*kv*(1-c) for i in range(3))
def axis_at(t, e3, w, Ia, Ip):
    # e3 unit axis, w lab angular velocity at t = 0
    w3 = sum(a*b for a, b in zip(w, e3)); wp = tuple(w[i] - w3*e3[i] for i in range(3))
    L = tuple(Ia*w3*e3[i] + Ip*wp[i] for i in range(3)); Lm = math.sqrt(sum(x*x for x in L))
    return rot(e3, tuple(x/Lm for x in L), Lm/Ip*t), L, 0.5*(Ia*w3*w3 + Ip*sum(x*x for x in wp)), Lm/Ip
if __name__ == "__main__":
    rho, r, s = 7900, 1.6e-3, 4e-3
    m = rho*4/3*math.pi*r**3; Ia = 2*0.4*m*r*r; Ip = 2*(0.4*m*r*r + m*(s/2)**2)
    for t in (0.016,):
        a, L, E, Om = axis_at(t, (1, 0, 0), (200, 0, 50), Ia, Ip)
        print("t %.3f s: axis %s, L %s, E %.6e J, precession %.4f rad/s" % (t, a, L, E, Om))
