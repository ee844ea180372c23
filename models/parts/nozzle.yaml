# Nozzle of a solenoid common-rail injector (Bosch UNIJET type, after Dongiovanni & Coppo):
# the needle seat (a conical poppet), the sac, and the holes with the lift-history discharge
# coefficient (D10–D13) plus hole friction (D5–D6) and inlet cavitation (D7–D9).
#
# CHOSEN (the paper gives no nozzle geometry; typical CRI values, stated in the injector model
# models/solenoid_injector.yaml): 7 holes of 0.14 mm, 1 mm long, inlets rounded to r = 20 um
# (r/d = 0.14, hydro-erosive grinding); transient coefficient 0.55 at xi0 = 60 um, 0.75 at
# xi_M = 500 um; steady curve 0.70 -> 0.86; tau 0.15 ms (K3, K4 of D12 are not in the text);
# seat line 2.5 mm at 30 deg, seat cd 0.85 ("above 0.8 for most lifts"); sac 0.4 mm3.
circuit: nozzle
description: needle seat, sac and nozzle holes
parameters:
  n_holes: {default: 7, description: number of holes, min: 1}
  d_hole: {default: 0.14 mm, description: hole diameter, min: 0}
  l_hole: {default: 1 mm, description: hole length (wall friction D5–D6), min: 0}
  r_inlet: {default: 20 um, description: inlet radius of the holes (cavitation D7–D9), min: 0}
  xi_M: {default: 500 um, description: maximum needle-seat clearance (D11), min: 0}
  p_start: {default: 4 MPa, description: initial sac pressure}
ports:
  gallery: seat.a        # the delivery chamber around the needle (hydraulic)
  needle: seat.flange    # the needle (mechanical)
  cylinder: holes.b      # the combustion chamber or the rate meter (hydraulic)
components:
  seat_face: {type: piston, D_p: 2.5 mm}
  seat:   {type: cone_poppet, D_seat: 2.5 mm, alpha: 30 deg, cd: 0.85, pressure_force: 0,
           K_jet: 0}
  sac:    {type: chamber, volume: 0.4 mm^3, p0: "@p_start"}
  holes:
    type: nozzle_holes
    n: "@n_holes"
    d: "@d_hole"
    l: "@l_hole"
    r: "@r_inlet"
    xi0: 60 um
    mu_d0: 0.55
    xi_M: "@xi_M"
    mu_dM: 0.75
    mu_s: [[0 mm, 0.70], [0.1 mm, 0.80], [0.6 mm, 0.86]]
    tau: 0.15 ms
connections:
  - [seat.flange, seat_face.flange, holes.flange]
  - [seat.b, sac.port, seat_face.port, holes.a]
