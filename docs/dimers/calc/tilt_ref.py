# Reference for the tilted rigid-dimer landing (planar: COM x, z, tilt angle th about y), frictionless,
# linear spring-dashpot (k_n = 2.5e6 N/m, gamma_n = 9.395 N s/m) on the lower sphere against the plane z = 0,
# under g; the force attractive (limitForce off) or, with "clip", clipped at zero (limitForce on, YADE).
# Fine-step velocity Verlet (dt = 1e-9 s) from contact onset to t = 6e-5 s; also the impulsive closed form.
# Usage: python3 tilt_ref.py [onset speed (m/s)] [clip]
import math, sys
rho=7900; r=1.6e-3; s=4e-3; k=2.5e6; gam=9.395; g=9.81
m=rho*4/3*math.pi*r**3; M=2*m; Ip=2*(0.4*m*r*r+m*(s/2)**2)
th0=math.radians(30); v0=float(sys.argv[1]) if len(sys.argv)>1 else 0.1204
clip = len(sys.argv)>2 and sys.argv[2]=="clip"
# state: z of COM, vz, th, om (om = d th/dt; positive om raises the lower sphere at x<0 ... sign below)
# lower sphere centre: x1 = -s/2 cos th, z1 = z - s/2 sin th
z = s/2*math.sin(th0) + r  # contact onset
vz=-v0; th=th0; om=0.0; x=0.0; vx=0.0
dt=1e-9
def force(z,vz,th,om):
    z1 = z - s/2*math.sin(th); vz1 = vz - s/2*math.cos(th)*om
    d = r - z1
    if d<=0: return 0.0,0.0
    F = k*d - gam*vz1
    if clip: F=max(F,0.0)
    # torque about y of F at lever x1 = -s/2 cos th: tau_y = z-arm... planar: d(th)/dt defined so z1 = z - s/2 sin th
    # generalized force on th: F * dz1/dth = F * (-s/2 cos th)
    return F, F*(-s/2*math.cos(th))
F,Q=force(z,vz,th,om); t=0; touched=False; tc=None; T_END=6e-5
while True:
    vz += 0.5*dt*(F/M - g); om += 0.5*dt*Q/Ip
    z += dt*vz; th += dt*om
    F,Q=force(z,vz,th,om)
    vz += 0.5*dt*(F/M - g); om += 0.5*dt*Q/Ip
    t+=dt
    if F!=0: touched=True
    if touched and F==0 and (z - s/2*math.sin(th)) > r and tc is None: tc=t
    if t >= T_END - 0.5*dt: break
print("contact time %.4e s; at t = %.1e s: vz_com %.6f m/s, |omega_y| %.4f rad/s"%(tc,t,vz,-om))
rx=s/2*math.cos(th0); meff=1/(1/M+rx*rx/Ip); zeta=gam/(2*math.sqrt(k*meff))
e=math.exp(-math.pi*zeta/math.sqrt(1-zeta*zeta)); J=meff*(1+e)*v0
print("impulsive limit: m_eff %.5e kg, e %.4f, J %.5e N s, vz_com %.6f, |omega| %.4f rad/s"%(meff,e,J,-v0+J/M,J*rx/Ip))
