# Solenoid common-rail injector, Bosch UNIJET type, after Dongiovanni & Coppo (EQUATIONS.md
# D1–D41): rail, line and inlet duct (1-D pipes), control volume with feed hole Z, discharge
# hole A and the piston-dependent passage R_AZ, control valve (armature and pin, 2 DOF, solenoid with the D26
# magnetic circuit, peak-and-hold driver), control piston + needle (with stops, axial
# deformation and injector-body springs), delivery chamber, needle seat, sac, nozzle holes with
# the lift-history discharge coefficient, leakages R_P and R_n into C_T and back through R_T.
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
  # --- rail, line, inlet -------------------------------------------------------------------
  rail:          {type: pressure_source, p: 140 MPa}
  rail_throttle: {type: orifice, d: 1.2 mm, cd: 0.8}
  line:          {type: pipe, L: 300 mm, d: 2.4 mm, N: 15, wall_thickness: 1.8 mm, p0: "@rail.p"}
  inlet:         {type: chamber, volume: 150 mm^3, p0: "@rail.p"}
  duct:          {type: pipe, L: 80 mm, d: 2 mm, N: 5, wall_thickness: 5 mm, p0: "@rail.p"}
  gallery:       {type: chamber, volume: 120 mm^3, p0: "@rail.p"}
  # --- control volume and control valve --------------------------------------------------
  z:       {type: orifice, d: 249 um, cd: 0.69}
  cv_z:    {type: chamber, volume: 40 mm^3, p0: "@rail.p"}
  r_az:    {type: seat_valve, d: 0.5 mm, cd: 0.7, orientation: -1, x_seat: 0.7 mm,
            pressure_force: 0}
  cv_a:    {type: chamber, volume: 4 mm^3, p0: "@rail.p"}
  a:       {type: orifice, d: 280 um, cd: 0.67}
  vch:     {type: chamber, volume: 2 mm^3, p0: "@rail.p"}
  valve:   {type: ball_poppet, D_b: 0.9 mm, theta: 60 deg, D_S: 0.5 mm, cd: 0.7}
  c_t:     {type: chamber, volume: 1 cm^3, p0: 1 bar}
  r_t:     {type: orifice, d: 1 mm, cd: 0.7}
  tank:    {type: tank, p: 1 bar}
  # --- solenoid, armature and pin (2 DOF) ---------------------------------------------------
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
  gnd: {type: ground}
  coil:
    type: solenoid
    N: 32
    R: 0.3 ohm
    A1: 30 mm^2
    A2: 40 mm^2
    g10: 185 um
    g20: 185 um
    d3_e: 5.1 mm
    d3_i: 5.0 mm
    t3: 0.65 mm
    d4_e: 8.1 mm
    d4_i: 8.0 mm
    t4: 1.5 mm
    d5_e: 12.05 mm
    d5_i: 12.0 mm
    t5: 0.05 mm
    B_sat: 2.5 T
  armature:     {type: mass, m: 2.5 g, x_min: -20 um, stop_k: 5e7 N/m, stop_delta: 0.5 um}
  pin:          {type: mass, m: 1.5 g, x_min: 0 m, stop_k: 1e8 N/m, stop_delta: 0.5 um}
  lift_collar:  {type: contact, k: 5e7 N/m, c: 200 N*s/m, delta_t: 0.5 um}
  arm_spring:   {type: spring, k: 5 kN/m, preload: 5 N}
  fuel_drag:    {type: damper, c: 5 N*s/m}
  valve_spring: {type: spring, k: 20 kN/m, preload: 35 N}
  pin_stop:     {type: contact, gap: 80 um, k: 1e8 N/m, c: 600 N*s/m, delta_t: 0.5 um}
  valve_holder: {type: mass, m: 1 g}
  body_c:       {type: spring, k: 5e7 N/m}
  body_c_loss:  {type: damper, c: 300 N*s/m}
  stretch_c:    {type: piston, D_p: 1.954 mm, orientation: -1}
  stator:       {type: fixed}
  # --- control piston and needle --------------------------------------------------------
  piston_a:     {type: piston, D_p: 2.0 mm, orientation: -1}
  piston_z:     {type: piston, D_p: 4.15 mm, D_r: 2.0 mm, orientation: -1}
  plunger:      {type: mass, m: 4 g}
  push_rod:     {type: contact, k: 5e8 N/m, c: 500 N*s/m, delta_t: 0.5 um}
  needle:       {type: mass, m: 3 g, x_min: 0 m, stop_k: 2e8 N/m, stop_delta: 0.5 um}
  needle_spring: {type: spring, k: 30 kN/m, preload: 50 N}
  guide:        {type: piston, D_p: 4.0 mm, D_r: 2.5 mm}
  seat_face:    {type: piston, D_p: 2.5 mm}
  top_stop:     {type: contact, gap: 364 um, k: 1e9 N/m, c: 500 N*s/m, delta_t: 0.5 um}
  stop_piece:   {type: mass, m: 2 g}
  parts:        {type: rod, l0: 60 mm, A: 1.45 mm^2}
  parts_loss:   {type: damper, c: 150 N*s/m}
  holder:       {type: mass, m: 2 g}
  body:         {type: spring, k: 4.3e7 N/m}
  body_loss:    {type: damper, c: 450 N*s/m}
  stretch:      {type: piston, D_p: 4.385 mm}
  ground:       {type: fixed}
  # --- nozzle ----------------------------------------------------------------------------
  seat:   {type: cone_poppet, D_seat: 2.5 mm, alpha: 30 deg, cd: 0.85, pressure_force: 0,
           K_jet: 0}
  sac:    {type: chamber, volume: 0.4 mm^3, p0: "@cyl.p"}
  holes:
    type: nozzle_holes
    n: 7
    d: 0.14 mm
    l: 1 mm
    r: 20 um
    xi0: 60 um
    mu_d0: 0.55
    xi_M: 500 um
    mu_dM: 0.75
    mu_s: [[0 mm, 0.70], [0.1 mm, 0.80], [0.6 mm, 0.86]]
    tau: 0.15 ms
  cyl:    {type: tank, p: 4 MPa}
  # --- leakages --------------------------------------------------------------------------
  r_p:    {type: laminar_leak, d: 4.15 mm, gap: 2.5 um, length: 10 mm}
  r_n:    {type: laminar_leak, d: 4.0 mm, gap: 2.5 um, length: 8 mm}
connections:
  - [rail.port, rail_throttle.a]
  - [rail_throttle.b, line.a]
  - [line.b, inlet.port, duct.a, z.a, r_p.a, stretch.port, stretch_c.port]
  - [duct.b, gallery.port, seat.a, r_n.a, guide.port]
  - [z.b, cv_z.port, r_az.a, piston_z.port]
  - [r_az.b, cv_a.port, a.a, piston_a.port]
  - [a.b, vch.port, valve.a]
  - [valve.b, c_t.port, r_t.a, r_p.b, r_n.b]
  - [r_t.b, tank.port]
  - [driver.p, coil.p]
  - [coil.n, driver.n, gnd.pin]
  - [coil.flange_a, armature.flange, lift_collar.flange_a, arm_spring.flange_b,
     fuel_drag.flange_a]
  - [lift_collar.flange_b, pin.flange, valve.flange, valve_spring.flange_a, pin_stop.flange_a]
  - [pin_stop.flange_b, valve_holder.flange, body_c.flange_a, body_c_loss.flange_a,
     stretch_c.flange]
  - [coil.flange_b, valve_spring.flange_b, body_c.flange_b, body_c_loss.flange_b,
     stator.flange]
  - [piston_a.flange, piston_z.flange, plunger.flange, push_rod.flange_b, top_stop.flange_a,
     r_az.flange]
  - [push_rod.flange_a, needle.flange, needle_spring.flange_a, guide.flange, seat_face.flange,
     seat.flange, holes.flange]
  - [top_stop.flange_b, stop_piece.flange, parts.flange_a, parts_loss.flange_a]
  - [parts.flange_b, parts_loss.flange_b, holder.flange, body.flange_a, body_loss.flange_a,
     stretch.flange]
  - [needle_spring.flange_b, body.flange_b, body_loss.flange_b, ground.flange,
     arm_spring.flange_a, fuel_drag.flange_b]
  - [seat.b, sac.port, seat_face.port, holes.a]
  - [holes.b, cyl.port]
report:
  injector:
    driver: driver
    nozzle: holes
    needle: needle
    control_valve: pin
    control_volume: cv_z
    supply: rail_throttle
    return: r_t
    control_flow: valve
    leaks: [r_p, r_n]
simulation: {t_end: 3.5 ms, dt: 2 us, rtol: 1e-7, initialize: static}
