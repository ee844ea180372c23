# Spring-loaded check valve (an inlet/delivery valve of a pump, or an injector's pressure-holding
# valve): a poppet on a flat seat, pushed shut by a preloaded spring, between a supply whose
# pressure rises and falls and a delivery chamber that drains through an orifice.
#
# Values (none from the reference papers; chosen as a small valve of this kind and stated here):
#   seat d = 2 mm, cd 0.7                     typical small seat, sharp-edged discharge
#   poppet 2 g, spring 20 kN/m, preload 10 N  opens at 10 N / (pi/4 (2 mm)^2) = 3.2 MPa
#   lift stop 0.3 mm                          curtain area pi d x = seat area at d/4 = 0.5 mm,
#                                             so the stop limits the flow
#   guide damping 10 N s/m                    ~0.8 of critical (2 sqrt(k m) = 12.6 N s/m): without
#                                             it this valve chatters at its ~500 Hz natural
#                                             frequency, as undamped check valves do
#   stops: stiffness 1e8 N/m, critical damping (mass defaults)
#   supply 0 -> 10 MPa in 1 ms, held, back to 0 by 4 ms; delivery 100 mm3 draining through
#   a 0.5 mm orifice to 1 bar; ISO 4113 at 40 degC
circuit: check_valve
description: "spring-loaded check valve between a rising and falling supply and a draining chamber"
fluid: {model: iso4113, temperature: 40 degC}
components:
  supply:
    type: pressure_source
    p: [[0 ms, 1 bar], [1 ms, 10 MPa], [3 ms, 10 MPa], [4 ms, 1 bar]]
  valve:    {type: seat_valve, d: 2 mm, cd: 0.7}
  poppet:   {type: mass, m: 2 g, x_min: 0 mm, x_max: 0.3 mm}
  spring:   {type: spring, k: 20 kN/m, preload: 10 N}
  guide:    {type: damper, c: 10 N*s/m}
  body:     {type: fixed}
  delivery: {type: chamber, volume: 100 mm^3, p0: 1 bar}
  drain:    {type: orifice, d: 0.5 mm, cd: 0.7}
  tank:     {type: tank, p: 1 bar}
connections:
  - [supply.port, valve.a]
  - [valve.b, delivery.port, drain.a]
  - [drain.b, tank.port]
  - [valve.flange, poppet.flange, spring.flange_a, guide.flange_a]
  - [spring.flange_b, guide.flange_b, body.flange]
simulation: {t_end: 5 ms, dt: 5 us, rtol: 1e-6}
