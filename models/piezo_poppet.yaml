# A piezo stack opening a ball poppet between a high-pressure and a low-pressure chamber
# (the control valve of a piezo injector, P1–P15). The rail pressure acts on the ball side
# and holds the ball on its seat; the stack, driven by a 150 V trapezoid, pushes it open
# through a tappet and a small clearance.
#
# Values (the piezo paper gives no stack or valve data; chosen as a typical injector stack
# and small control valve, and stated here):
#   stack: 360 layers of 80 um, 7 x 7 mm, d33 600 pm/V, E 50 GPa, C 5 uF
#     free stroke N d33 u = 32 um at 150 V, blocked force 2.8 kN, stiffness 85 kN/mm
#   drive: 150 V, rise 0.1 ms, hold 0.5 ms, fall 0.1 ms, through 2 ohm of wiring
#   ball 2 mm on a 90 deg seat (theta 45 deg), 1.2 mm bore; spring 20 N preload; clearance
#     tappet-ball 5 um; rail 100 MPa through a 0.3 mm feed into 200 mm3; low side 50 mm3
#     drained through 0.5 mm to 1 bar; ISO 4113 at 40 degC
circuit: piezo_poppet
description: "piezo stack opening a ball poppet between high- and low-pressure chambers"
fluid: {model: iso4113, temperature: 40 degC}
components:
  drive:  {type: voltage_pulse, V_max: 150 V, t_start: 0.1 ms, t_rise: 0.1 ms, t_hold: 0.5 ms,
           t_fall: 0.1 ms}
  wire:   {type: resistor, R: 2 ohm}
  gnd:    {type: ground}
  stack:  {type: piezo_stack, N: 360, t: 80 um, A: 49 mm^2, d33: 600e-12 m/V, E: 50 GPa,
           C: 5 uF, c: 500 N*s/m}
  body:   {type: fixed}
  tappet: {type: mass, m: 2 g}
  push:   {type: contact, gap: 5 um, k: 1e8 N/m, c: 200 N*s/m, delta_t: 10 nm}
  ball:   {type: mass, m: 0.5 g, x_min: 0 m}
  spring: {type: spring, k: 20 kN/m, preload: 20 N}
  valve:  {type: ball_poppet, D_b: 2 mm, theta: 45 deg, D_S: 1.2 mm, cd: 0.7}
  rail:   {type: pressure_source, p: 100 MPa}
  feed:   {type: orifice, d: 0.3 mm, cd: 0.7}
  hp:     {type: chamber, volume: 200 mm^3, p0: 100 MPa}
  lp:     {type: chamber, volume: 50 mm^3, p0: 1 bar}
  drain:  {type: orifice, d: 0.5 mm, cd: 0.7}
  tank:   {type: tank}
connections:
  - [drive.p, wire.p]
  - [wire.n, stack.p]
  - [stack.n, drive.n, gnd.pin]
  - [body.flange, stack.flange_a, spring.flange_b]
  - [stack.flange_b, tappet.flange, push.flange_a]
  - [push.flange_b, ball.flange, valve.flange, spring.flange_a]
  - [rail.port, feed.a]
  - [feed.b, hp.port, valve.b]
  - [valve.a, lp.port, drain.a]
  - [drain.b, tank.port]
simulation: {t_end: 1.2 ms, dt: 1 us, rtol: 1e-6}
