# A four-cylinder common-rail system: a cam-driven high-pressure pump with inlet and outlet
# check valves and plunger leakage, a rail with its pressure sensor and a solenoid pressure
# control valve (PCV) in a closed loop (sensor -> PID on the setpoint p_set, with the valve's
# static characteristic as feed-forward -> PCV current), four high-pressure lines (1-D pipes,
# with waves) to four solenoid injectors (models/parts/solenoid_injector.yaml, the Dongiovanni
# & Coppo injector), each with its peak-and-hold driver firing a pilot and a main in the firing
# order 1-3-4-2, every engine cycle. The pump and the PCV are the library's assemblies
# (inline_pump, pressure_control_valve): one line each, their parts reached by path
# (pump.outlet.ball.x, pcv.seat.mdot; injnet draw --expand).
#
# The first system beyond the reference papers: nothing here is from them except the
# injectors. CHOSEN (orders of magnitude of passenger-car systems, stated):
#   engine: four-stroke, 2000 rpm (a parameter, and the speed of the crank-angle column);
#     one cycle = 720 deg = 60 ms at 2000 rpm; injections 180 deg apart in the order 1-3-4-2,
#     the first command 2 ms into every cycle
#   pump: one plunger of 6 mm on a two-lobe cam driven at engine speed (as a CP4.1: two
#     strokes per crank revolution, four per cycle, one per injection), stroke 6 mm
#     (170 mm3 per stroke), 60 mm3 dead volume (the cam drives the plunger: the follower
#     does not lift off); fed at 0.5 MPa by the transfer pump; the plunger's guide 10 mm long
#     with 2 um radial clearance (a lapped fit; laminar leakage to the inlet, about 0.09 mm3/ms
#     at 140 MPa: pi d c^3 dp / (12 mu L))
#   check valves: 3 mm balls on 90 deg seats with 1.5 mm bores (3.53 mm2 seated), 0.2 g,
#     0.3 mm lift; inlet spring 0.5 N, outlet spring 2 N (both 2 kN/m): the cracking pressures
#     0.5 N / 3.53 mm2 = 0.141471 MPa and 2 N / 3.53 mm2 = 0.565884 MPa; stops 0.5 um deep;
#     fed by 3 mm passages (the drillings from the gallery and from the plunger chamber to
#     their seats), whose fluid damps the balls: the transient flow force (Merritt)
#   rail: 20 cm3, sensor on it; the line from the pump 150 mm x 3 mm
#   pressure control valve: the library's documented PCV (pressure_control_valve, as in
#     models/pump_rail_pcv.yaml): a 1.5 mm ball on a 0.8 mm bore (0.8836 mm2 seated), 0.1 mm
#     lift, a spring that holds 10 MPa without current (20 kN/m), a proportional magnet of
#     80 N/A with a 1 ms coil lag, armature, pin and ball 4 g on a 10 mm armature 0.1 mm from
#     its pole (its squeeze film damps it), to the tank; the jet's steady flow force by
#     momentum theory (K_jet 1, P15), which the loop's integral corrects
#   rail-pressure control (the PCV's current, as on first-generation common-rail systems: the
#     pump delivers its full stroke and the PCV spills what the rail does not take; chosen
#     over inlet metering because the metered pump's chamber fills only partly, which the
#     fluid model can only take through its pseudo-cavitation band):
#     setpoint p_set (140 MPa); feed-forward: the valve's static balance at no flow,
#     i_ff = (p_set - 10 MPa) A_s / k_F (a map through (10 MPa, 0 A) and (200 MPa, 2.0986 A),
#     computed from the valve's geometry, not tuned); PID (PI) trim on the rail pressure:
#     Kp 0.005 A/MPa (the valve holds 90.5 MPa per ampere, so a loop gain of 0.45), Ti 20 ms
#     (the integral settles in about Ti / loop gain = 44 ms, under a cycle), trim within
#     +-0.5 A; the current within 0-2.5 A
#   lines to the injectors: 1.2 mm rail throttles, 300 mm x 2.4 mm bore, 1.8 mm steel wall,
#     15 cells (as on the single-injector bench)
#   cell damping 0.1 on every pipe (the lines, the pump's and each injector's duct;
#     NUMERICAL, not physics: the pipe's cell_damping, docs/equations.md D14): steady friction
#     leaves the lines' cell modes (15-28 kHz) ringing for tens of ms after every injection
#     (damping ratios ~1e-4), and the integrator follows them at ~1 step per us. One injector
#     on its line from a constant rail (benchmarks/bench_idle.py), steps a cycle and the error
#     of one injection on the 15-cell line against a 60-cell line without damping, at 100 /
#     140 / 160 MPa:
#       beta 0:     80,792 steps   -0.38 / -0.55 / -0.28 %
#       beta 0.05:  37,595 steps   -0.41 / -0.54 / -0.36 %
#       beta 0.1:   33,524 steps   -0.43 / -0.52 / -0.42 %   <- chosen
#       beta 0.2:   30,770 steps   -0.47 / -0.49 / -0.52 %
#     0.1 takes 60 % of an idle injector's steps away for at most 0.14 % of quantity (the
#     damping is scale-selective, (2 beta c / dx) sin^4(k dx / 2): the resolved 3-7 kHz line
#     modes keep most of theirs; the second-difference form tried first, sin^2, cost 0.13 %
#     at beta 0.01 for 42,753 steps and 0.6 % at 0.05); it vanishes as the cells shrink
#   drive: pilot 0.3 ms, dwell 0.45 ms, main 0.7 ms (17 A peak for 0.25 ms, 11 A hold), every
#     720 deg; the reference injector's shortest pilot at 140 MPa lies between 0.25 ms
#     (nothing injected) and 0.3 ms (3.4 mm3 on the bench of models/solenoid_injector.yaml)
#   cylinders: 4 MPa back pressure (as on a rate meter); return to a 1 bar tank
# Run it cycle by cycle to its periodic state: injnet simulate common_rail_4cyl
# --until-periodic 0.1% --max-cycles 20 --keep last (docs/make_cycles.py draws the settling
# and a setpoint step per crank angle).
circuit: common_rail_4cyl
description: four-cylinder common-rail system, cam-driven pump, rail with a closed-loop PCV, four solenoid injectors firing 1-3-4-2
fluid: {model: iso4113, temperature: 40 degC}
parameters:
  engine_speed: {default: 2000 rpm, description: engine speed, min: 0}
  p_set: {default: 140 MPa, description: rail pressure setpoint, min: 0}
  p_rail: {default: "@p_set", description: initial rail pressure}
  ET: {default: 0.7 ms, description: energising time of the main injections, min: 0}
  ET_pilot: {default: 0.3 ms, description: energising time of the pilots, min: 0}
  dwell: {default: 0.45 ms, description: dwell between pilot and main commands, min: 0}
components:
  # --- low-pressure supply and high-pressure pump ----------------------------------------
  feed:      {type: pressure_source, p: 0.5 MPa}
  pump:      {type: inline_pump, lobes: 2, d_plunger: 6 mm, stroke: 6 mm, speed: "@engine_speed",
              V_dead: 60 mm^3, p0: 0.5 MPa,
              p_crack_in: 0.141471 MPa, d_seat_in: 1.5 mm, d_ball_in: 3 mm, lift_in: 0.3 mm,
              k_in: 2 kN/m, m_in: 0.2 g, p_crack_out: 0.565884 MPa, d_seat_out: 1.5 mm,
              d_ball_out: 3 mm, lift_out: 0.3 mm, k_out: 2 kN/m, m_out: 0.2 g, l_feed: 3 mm,
              gap: 2 um, L_guide: 10 mm,
              inlet.ball.stop_delta: 0.5 um, outlet.ball.stop_delta: 0.5 um}
  pump_line: {type: pipe, L: 150 mm, d: 3 mm, N: 5, wall_thickness: 2 mm, p0: "@p_rail",
              cell_damping: 0.1}
  # --- rail, pressure control valve and its controller ------------------------------------
  rail:      {type: chamber, volume: 20 cm^3, p0: "@p_rail"}
  sensor:    {type: pressure_sensor}
  pcv:       {type: pressure_control_valve, p_crack: 10 MPa, d_seat: 0.8 mm, d_ball: 1.5 mm,
              k: 20 kN/m, lift: 0.1 mm, m: 4 g, k_F: 80 N/A, tau: 1 ms,
              d_armature: 10 mm, h_armature: 0.1 mm}
  tank:      {type: tank, p: 1 bar}
  setpoint:  {type: constant, value: "@p_set"}
  ff:        {type: map_1d, table: [[10 MPa, 0 A], [200 MPa, 2.0986 A]]}
  pid:       {type: pid, Kp: 0.005 A/MPa, Ti: 20 ms, y_min: -0.5 A, y_max: 0.5 A}
  current:   {type: sum}
  limit:     {type: saturation, y_min: 0 A, y_max: 2.5 A}
  # --- four lines and injectors (cylinders 1-3-4-2 at 0, 180, 360, 540 deg) -----------------
  thr1:  {type: orifice, d: 1.2 mm, cd: 0.8}
  line1: {type: pipe, L: 300 mm, d: 2.4 mm, N: 15, wall_thickness: 1.8 mm, p0: "@p_rail",
          cell_damping: 0.1}
  inj1:  {type: subcircuit, file: parts/solenoid_injector.yaml, p_start: "@p_rail",
          p_back: "@cyl1.p", duct_damping: 0.1, report: {driver: drv1}}
  drv1:  {type: peak_and_hold, i_peak: 17 A, t_peak: 0.25 ms, i_hold: 11 A, ET: "@ET",
          ET_pilot: "@ET_pilot", dwell: "@dwell", t_start: 2 ms, crank_angle: 0 deg,
          engine_speed: "@engine_speed", period: 720 degCA}
  gnd1:  {type: ground}
  cyl1:  {type: tank, p: 4 MPa}
  thr2:  {type: orifice, d: 1.2 mm, cd: 0.8}
  line2: {type: pipe, L: 300 mm, d: 2.4 mm, N: 15, wall_thickness: 1.8 mm, p0: "@p_rail",
          cell_damping: 0.1}
  inj2:  {type: subcircuit, file: parts/solenoid_injector.yaml, p_start: "@p_rail",
          p_back: "@cyl2.p", duct_damping: 0.1, report: {driver: drv2}}
  drv2:  {type: peak_and_hold, i_peak: 17 A, t_peak: 0.25 ms, i_hold: 11 A, ET: "@ET",
          ET_pilot: "@ET_pilot", dwell: "@dwell", t_start: 2 ms, crank_angle: 540 deg,
          engine_speed: "@engine_speed", period: 720 degCA}
  gnd2:  {type: ground}
  cyl2:  {type: tank, p: 4 MPa}
  thr3:  {type: orifice, d: 1.2 mm, cd: 0.8}
  line3: {type: pipe, L: 300 mm, d: 2.4 mm, N: 15, wall_thickness: 1.8 mm, p0: "@p_rail",
          cell_damping: 0.1}
  inj3:  {type: subcircuit, file: parts/solenoid_injector.yaml, p_start: "@p_rail",
          p_back: "@cyl3.p", duct_damping: 0.1, report: {driver: drv3}}
  drv3:  {type: peak_and_hold, i_peak: 17 A, t_peak: 0.25 ms, i_hold: 11 A, ET: "@ET",
          ET_pilot: "@ET_pilot", dwell: "@dwell", t_start: 2 ms, crank_angle: 180 deg,
          engine_speed: "@engine_speed", period: 720 degCA}
  gnd3:  {type: ground}
  cyl3:  {type: tank, p: 4 MPa}
  thr4:  {type: orifice, d: 1.2 mm, cd: 0.8}
  line4: {type: pipe, L: 300 mm, d: 2.4 mm, N: 15, wall_thickness: 1.8 mm, p0: "@p_rail",
          cell_damping: 0.1}
  inj4:  {type: subcircuit, file: parts/solenoid_injector.yaml, p_start: "@p_rail",
          p_back: "@cyl4.p", duct_damping: 0.1, report: {driver: drv4}}
  drv4:  {type: peak_and_hold, i_peak: 17 A, t_peak: 0.25 ms, i_hold: 11 A, ET: "@ET",
          ET_pilot: "@ET_pilot", dwell: "@dwell", t_start: 2 ms, crank_angle: 360 deg,
          engine_speed: "@engine_speed", period: 720 degCA}
  gnd4:  {type: ground}
  cyl4:  {type: tank, p: 4 MPa}
connections:
  - [feed.port, pump.inlet]
  - [pump.outlet, pump_line.a]
  - [pump_line.b, rail.port, sensor.port, pcv.a, thr1.a, thr2.a, thr3.a, thr4.a]
  - [pcv.b, tank.port, inj1.return, inj2.return, inj3.return, inj4.return]
  - [thr1.b, line1.a]
  - [line1.b, inj1.inlet]
  - [inj1.cylinder, cyl1.port]
  - [drv1.p, inj1.p]
  - [inj1.n, drv1.n, gnd1.pin]
  - [thr2.b, line2.a]
  - [line2.b, inj2.inlet]
  - [inj2.cylinder, cyl2.port]
  - [drv2.p, inj2.p]
  - [inj2.n, drv2.n, gnd2.pin]
  - [thr3.b, line3.a]
  - [line3.b, inj3.inlet]
  - [inj3.cylinder, cyl3.port]
  - [drv3.p, inj3.p]
  - [inj3.n, drv3.n, gnd3.pin]
  - [thr4.b, line4.a]
  - [line4.b, inj4.inlet]
  - [inj4.cylinder, cyl4.port]
  - [drv4.p, inj4.p]
  - [inj4.n, drv4.n, gnd4.pin]
  - [setpoint.y, pid.setpoint, ff.u]
  - [sensor.p, pid.measurement]
  - [pid.y, current.u1]
  - [ff.y, current.u2]
  - [current.y, limit.u]
  - [limit.y, pcv.i]
report:
  system: {rail: sensor, pump: pump.outlet.seat, spill: pcv.seat, supply: feed, return: tank}
simulation: {t_end: 60 ms, dt: 20 us, rtol: 1e-6, initialize: static,
             engine_speed: "@engine_speed"}
