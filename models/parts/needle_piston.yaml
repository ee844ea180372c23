# Needle and control-piston assembly of a solenoid common-rail injector (after Dongiovanni &
# Coppo, D31–D37, D41): the control piston under the control volume (two faces: the Z side
# and the inner A-side face S*_P, D33), the passage R_AZ that the piston top covers as it
# rises, the needle with its spring, guide and stops, and the stop chain through the moving
# parts and the injector body (k_B, D41), loaded by the fuel pressure.
#
# FROM THE PAPER: lift at zero pressure K2 = 364 um (D11).
# CHOSEN (see models/solenoid_injector.yaml): control piston 4.15 mm over a 2.0 mm inner face,
# needle guide 4.0 mm around a 2.5 mm seat line, masses piston 4 g, needle 3 g, needle spring
# 50 N + 30 kN/m; R_AZ a 0.5 mm drilling 0.7 mm above the piston's rest position; stop chain:
# push rod 5e8 N/m, the moving parts and nozzle as a 60 mm x 1.45 mm2 steel rod, the body
# spring k_B 4.3e7 N/m under a 15.1 mm2 pressure load; about 0.7 of critical damping.
circuit: needle_piston
description: control piston, needle, stops and the body compliance of the stop chain
parameters:
  D_piston: {default: 4.15 mm, description: control piston diameter, min: 0}
  stop_gap: {default: 364 um, description: needle lift to its stop at zero pressure (K2), min: 0}
  spring_preload: {default: 50 N, description: needle spring preload}
  k_body: {default: 4.3e7 N/m, description: injector body stiffness k_B, min: 0}
ports:
  cv_z: piston_z.port     # the control volume on the Z side (hydraulic)
  cv_a: piston_a.port     # the control volume on the A side, over the inner face (hydraulic)
  gallery: guide.port     # the delivery chamber around the needle guide (hydraulic)
  body_load: stretch.port # the fuel pressure that stretches the body (hydraulic)
  needle: needle.flange   # the needle, to the nozzle (mechanical)
  ground: ground.flange   # the injector body (mechanical)
components:
  r_az:    {type: seat_valve, d: 0.5 mm, cd: 0.7, orientation: -1, x_seat: 0.7 mm,
            pressure_force: 0}
  piston_a:     {type: piston, D_p: 2.0 mm, orientation: -1}
  piston_z:     {type: piston, D_p: "@D_piston", D_r: 2.0 mm, orientation: -1}
  plunger:      {type: mass, m: 4 g}
  push_rod:     {type: contact, k: 5e8 N/m, c: 500 N*s/m, delta_t: 0.5 um}
  needle:       {type: mass, m: 3 g, x_min: 0 m, stop_k: 2e8 N/m, stop_delta: 0.5 um}
  needle_spring: {type: spring, k: 30 kN/m, preload: "@spring_preload"}
  guide:        {type: piston, D_p: 4.0 mm, D_r: 2.5 mm}
  top_stop:     {type: contact, gap: "@stop_gap", k: 1e9 N/m, c: 500 N*s/m, delta_t: 0.5 um}
  stop_piece:   {type: mass, m: 2 g}
  parts:        {type: rod, l0: 60 mm, A: 1.45 mm^2}
  parts_loss:   {type: damper, c: 150 N*s/m}
  holder:       {type: mass, m: 2 g}
  body:         {type: spring, k: "@k_body"}
  body_loss:    {type: damper, c: 450 N*s/m}
  stretch:      {type: piston, D_p: 4.385 mm}
  ground:       {type: fixed}
connections:
  - [piston_z.port, r_az.a]
  - [piston_a.port, r_az.b]
  - [piston_a.flange, piston_z.flange, plunger.flange, push_rod.flange_b, top_stop.flange_a,
     r_az.flange]
  - [push_rod.flange_a, needle.flange, needle_spring.flange_a, guide.flange]
  - [top_stop.flange_b, stop_piece.flange, parts.flange_a, parts_loss.flange_a]
  - [parts.flange_b, parts_loss.flange_b, holder.flange, body.flange_a, body_loss.flange_a,
     stretch.flange]
  - [needle_spring.flange_b, body.flange_b, body_loss.flange_b, ground.flange]
