# Solenoid common-rail injector, Bosch UNIJET type, after Dongiovanni & Coppo (EQUATIONS.md
# D1–D41), on a test bench: rail, rail throttle and high-pressure line (1-D pipe), the injector
# (models/parts/solenoid_injector.yaml: inlet and duct, control volume with feed hole Z,
# discharge hole A and the piston-dependent passage R_AZ; parts/control_valve.yaml: armature and
# pin, 2 DOF, solenoid with the D26 magnetic circuit; parts/needle_piston.yaml: control piston
# + needle with stops, axial deformation and injector-body springs; parts/nozzle.yaml: needle
# seat, sac, nozzle holes with the lift-history discharge coefficient; leakages R_P and R_n
# into C_T and back through R_T), its peak-and-hold driver, the return tank and the rate
# meter's back pressure. Result columns are paths: inj.nozzle.holes.mdot, inj.piston.needle.x.
#
# FROM THE PAPER (EQUATIONS.md): Z 249 um, A 280 um (Table 1); cd(Z) 0.69, cd(A) 0.67 from
# Table 1's measured flows (5.3, 6.5 cm3/s at 10 MPa drop, 4 MPa back pressure); N = 32 turns,
# t3/t4/t5 = 0.65/1.5/0.05 mm, B* = 2.5 T (Table 3); needle/piston lift at zero pressure
# K2 = 364 um and its growth K1 = 1.59 um/MPa (D11), of which 0.41 um/MPa is the injector
# body (k_B); control-valve stroke lowered by 0.06 um/MPa by the body (k_Bc); ISO 4113 oil.
# CHOSEN (not in the paper; public literature for CRI-type injectors or physics, as noted):
#   rail outlet throttle 1.2 mm; line 300 mm x 2.4 mm bore, 1.8 mm steel wall (a typical
#   passenger-car high-pressure line); inlet duct 80 mm x 2 mm in the body
#   volumes: inlet 150 mm3, delivery chamber 120 mm3, control volume 40 + 4 mm3 split by R_AZ,
#   valve chamber 2 mm3, sac 0.4 mm3, C_T 1 cm3 — orders of magnitude of CRI injectors
#   R_AZ, piston-dependent: a 0.5 mm drilling from the Z side to the A side whose mouth the
#   piston top covers as it rises (a flat seat 0.7 mm above the piston's rest position, so
#   the curtain pi d (0.7 mm - x) throttles the last ~125 um below the ceiling; at the D11
#   maximum lift, 0.59 mm at 140 MPa and 0.61 mm at 160 MPa, it is 12 % and 32 % narrower)
#   control piston 4.15 mm over a 2.0 mm inner face (S*_P under the A-side volume), needle
#   guide 4.0 mm, seat line 2.5 mm at 30 deg: the piston is larger than the guide so that
#   the injector closes when the control volume refills. The piston and the control volume
#   set the opening: at 140 MPa the needle's seat load vanishes at 77 MPa in the control
#   volume, which Z and A drain towards ~70 MPa with the valve open, so the needle leaves
#   its seat ~320 us after the valve opens (the slow end of the fall) and rises at ~0.9 m/s
#   (0.6 m/s at 80 MPa).
#   They were chosen together so that the pilot stays at a few mm3 (ET 300 us) while the
#   needle nearly reaches its stop by ET 1230 us, where the paper's body-deformation figures
#   are taken (a 4.3 mm piston over 8 mm3 opened too slowly: the needle stayed ballistic and
#   leaving the body compliance out gave +0.6 % / +7 % instead of the paper's -4.3 / -3.6 %)
#   masses: piston 4 g, needle 3 g, armature 2.5 g, pin with ball 1.5 g; needle spring
#   50 N + 30 kN/m; valve spring 35 N + 20 kN/m; stroke of the pin 80 um; a light armature
#   spring (5 N, 5 kN/m) keeps the armature on the pin's collar, and fuel drag (5 N s/m)
#   damps its overtravel (without them it rattles freely after closing)
#   control valve ball 0.9 mm on a 120 deg seat (theta 60 deg) with a 0.5 mm bore: 0.16 mm2
#   seated (22 N at 140 MPa, 25 N at 160, held by the 35 N spring); its curtain at full lift
#   (1.05e-7 m2) exceeds the A hole (6.2e-8 m2), so A controls the outflow, as the paper says
#   solenoid geometry: as models/solenoid_actuator.yaml but with 185 um air gaps at rest, so
#   that the inductance with the control valve closed is 133 uH (Table 3: 134 uH computed,
#   137 uH measured at 5 kHz on the injector at rest); 253 uH with the armature attracted
#   driver: 17 A peak for 0.25 ms, 11 A hold (the smaller gaps pull harder per ampere; these
#   keep the valve's opening at ~56 us after the command), 48 V, -48 V quench; start at 0.2 ms
#   deformation: the stop chain piston -> contact -> rod (moving parts and nozzle lumped in an
#   equivalent D41 rod, 60 mm x 1.45 mm2 = 5.1e6 N/m; a real push rod alone is ~5x stiffer)
#   -> holder -> body spring k_B (4.3e7 N/m, with the body's pressure load on 15.1 mm2) is set
#   to give K1 = 1.59 um/MPa with 0.41 um/MPa from the body, as measured in this model with
#   the piston pushed up against the stop (ET 2.2 ms, 80 and 160 MPa); the valve stop holder: k_Bc
#   5e7 N/m under a 3 mm2 pressure load gives -0.06 um/MPa; structural damping of these
#   compliant parts about 0.7 of critical (without it they ring undamped at ~30 kHz)
#   nozzle: 7 holes of 0.14 mm, 1 mm long (wall friction D5–D6), inlets rounded to r = 20 um
#   (r/d = 0.14, hydro-erosive grinding; below r/d ~ 0.12 the holes cavitate, D7–D9, as
#   larger holes of the nozzle study do); transient coefficient 0.55 at xi0 = 60 um, 0.75 at
#   xi_M = 500 um; steady curve 0.70 -> 0.86; tau 0.15 ms (D10–D13; K3, K4 not in the text)
#   needle seat cd 0.85 ("above 0.8 for most lifts"); leaks: annuli of 2.5 um (piston guide,
#   4.15 mm x 10 mm; needle guide 4 mm x 8 mm); R_T 1 mm; back pressure 4 MPa (a rate-meter
#   test bench), tank 1 bar; ISO 4113 at 40 degC
circuit: solenoid_injector
description: "solenoid common-rail injector, Bosch UNIJET type (Dongiovanni & Coppo, D1-D41)"
fluid: {model: iso4113, temperature: 40 degC}
components:
  rail:          {type: pressure_source, p: 140 MPa}
  rail_throttle: {type: orifice, d: 1.2 mm, cd: 0.8}
  line:          {type: pipe, L: 300 mm, d: 2.4 mm, N: 15, wall_thickness: 1.8 mm, p0: "@rail.p"}
  inj:
    type: subcircuit
    file: parts/solenoid_injector.yaml
    p_start: "@rail.p"
    p_back: "@cyl.p"
    report: {driver: driver, supply: rail_throttle}
  driver:
    type: peak_and_hold
    i_peak: 17 A
    t_peak: 0.25 ms
    i_hold: 11 A
    ET: 1 ms
    t_start: 0.2 ms
    V_supply: 48 V
    V_min: -48 V
    K: 100 V/A
  gnd:    {type: ground}
  tank:   {type: tank, p: 1 bar}
  cyl:    {type: tank, p: 4 MPa}
connections:
  - [rail.port, rail_throttle.a]
  - [rail_throttle.b, line.a]
  - [line.b, inj.inlet]
  - [inj.return, tank.port]
  - [inj.cylinder, cyl.port]
  - [driver.p, inj.p]
  - [inj.n, driver.n, gnd.pin]
simulation: {t_end: 3.5 ms, dt: 2 us, rtol: 1e-7, initialize: static}
