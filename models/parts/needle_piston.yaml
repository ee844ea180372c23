# Control piston and needle of a solenoid common-rail injector (after Dongiovanni & Coppo,
# D31–D36, D41): the control piston under the control volume (two faces: the Z side and the
# inner A-side face S*_P, D33) and over the leakage chamber C_T (p_T S_P, D32), the passage
# R_AZ that the piston top covers as it rises, the needle under C_T (-p_T S_n) with its
# spring, the piston's stop on the injector body and the body's compliance k_B, loaded by the
# fuel pressure. Piston and needle are each a part that shortens under its own load (D41): two
# halves joined by the part's sections, so that the control-volume force, the contact force and
# the needle's pressure force F_S (from the nozzle) compress them where they act.
#
# CALIBRATED (at 140 MPa only; 80 MPa, K1, K2 are predictions, docs/validation.md):
#   stop_gap and k_body, to the maximum needle-seat clearance of Fig. 12a at 140 MPa
#   (D11: 586.6 um) and the body's share of it (0.41 um/MPa x 140 MPa = 57.4 um), both with
#   the needle at rest on its stop; the control piston's 4.15 mm was chosen in issue 4 against
#   Fig. 13 (the volume lost without body deformation at 140 and 80 MPa) and is kept
# CHOSEN (see models/solenoid_injector.yaml; plausible UNIJET-type dimensions, steel, not
#   tuned): control piston over a 2.0 mm inner face, 15 mm long at 4.15 mm then 30 mm
#   of 3.0 mm push rod (D41: 3.9e7 N/m); needle 10 mm at 3.0 mm, 12 mm of 4.0 mm guide,
#   12 mm at 2.8 mm down to the tip (D41: 4.9e7 N/m); masses piston 2 + 2 g, needle
#   1.5 + 1.5 g; needle spring 50 N + 30 kN/m; R_AZ a 0.5 mm drilling 0.7 mm above the
#   piston's rest position; contacts: piston-needle 5e8 N/m, stop 1e9 N/m; the body's pressure
#   load on 15.1 mm2; about 0.7 of critical damping in every compliance
circuit: needle_piston
description: control piston, needle, the piston's stop and the body compliance k_B
parameters:
  D_piston: {default: 4.15 mm, description: "control piston diameter (calibrated: [Fig13-140, Fig13-80], in issue 4)", min: 0}
  stop_gap: {default: 438.8 um, description: "piston stroke to its stop, unloaded (calibrated: [Fig12a-140, Fig12a-body-140])", min: 0}
  spring_preload: {default: 50 N, description: needle spring preload}
  k_body: {default: 4.70e7 N/m, description: "injector body stiffness k_B (calibrated: [Fig12a-140, Fig12a-body-140])", min: 0}
ports:
  cv_z: piston_z.port     # the control volume on the Z side (hydraulic)
  cv_a: piston_a.port     # the control volume on the A side, over the inner face (hydraulic)
  tank_side: piston_t.port  # the leakage chamber C_T below the piston (hydraulic)
  body_load: stretch.port # the fuel pressure that stretches the body (hydraulic)
  needle: needle.flange   # the needle's tip, to the nozzle (mechanical)
  ground: ground.flange   # the injector body (mechanical)
components:
  r_az:    {type: seat_valve, d: 0.5 mm, cd: 0.7, orientation: -1, x_seat: 0.7 mm,
            pressure_force: 0}
  piston_a:     {type: piston, D_p: 2.0 mm, orientation: -1}
  piston_z:     {type: piston, D_p: "@D_piston", D_r: 2.0 mm, orientation: -1}
  piston_head:  {type: mass, m: 2 g}
  piston_rod:   {type: rod, l0: 15 mm, A: 13.53 mm^2, l0_2: 30 mm, A_2: 7.07 mm^2}
  piston_damp:  {type: damper, c: 280 N*s/m}
  piston_foot:  {type: mass, m: 2 g}
  piston_t:     {type: piston, D_p: "@D_piston"}
  push_rod:     {type: contact, k: 5e8 N/m, c: 500 N*s/m, delta_t: 0.5 um}
  needle_top:   {type: mass, m: 1.5 g}
  needle_t:     {type: piston, D_p: 4.0 mm, orientation: -1}
  needle_spring: {type: spring, k: 30 kN/m, preload: "@spring_preload"}
  needle_rod:   {type: rod, l0: 10 mm, A: 7.07 mm^2, l0_2: 12 mm, A_2: 12.57 mm^2, l0_3: 12 mm,
                 A_3: 6.16 mm^2}
  needle_damp:  {type: damper, c: 270 N*s/m}
  needle:       {type: mass, m: 1.5 g}
  top_stop:     {type: contact, gap: "@stop_gap", k: 1e9 N/m, c: 500 N*s/m, delta_t: 0.5 um}
  holder:       {type: mass, m: 2 g}
  body:         {type: spring, k: "@k_body"}
  body_loss:    {type: damper, c: 450 N*s/m}
  stretch:      {type: piston, D_p: 4.385 mm}
  ground:       {type: fixed}
connections:
  - [piston_z.port, r_az.a]
  - [piston_a.port, r_az.b]
  - [piston_t.port, needle_t.port]
  - [piston_a.flange, piston_z.flange, piston_head.flange, piston_rod.flange_b,
     piston_damp.flange_b, top_stop.flange_a, r_az.flange]
  - [piston_rod.flange_a, piston_damp.flange_a, piston_foot.flange, piston_t.flange,
     push_rod.flange_b]
  - [push_rod.flange_a, needle_top.flange, needle_t.flange, needle_spring.flange_a,
     needle_rod.flange_b, needle_damp.flange_b]
  - [needle_rod.flange_a, needle_damp.flange_a, needle.flange]
  - [top_stop.flange_b, holder.flange, body.flange_a, body_loss.flange_a, stretch.flange]
  - [needle_spring.flange_b, body.flange_b, body_loss.flange_b, ground.flange]
