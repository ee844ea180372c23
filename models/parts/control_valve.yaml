# Control valve of a solenoid common-rail injector with its solenoid (after Dongiovanni &
# Coppo): the valve chamber behind hole A, the ball on its seat, the pin and the armature
# (2 DOF, D38–D40), the D26 magnetic circuit (solenoid), the valve spring, the pin's stop and
# its holder on the body compliance k_Bc (D41, the valve's -0.06 um/MPa).
#
# FROM THE PAPER: N = 32 turns, t3/t4/t5 = 0.65/1.5/0.05 mm, B* = 2.5 T in every branch
# (Table 3, D28–D29).
# CALIBRATED: air gaps 185 um at rest, to Table 3's 134 uH with the valve closed (133 uH; 137 uH
# measured at 5 kHz); the holder's stiffness k_Bc to the valve's -0.06 um/MPa at 140 MPa only
# (Fig. 12b: the stroke at rest on its stop, with the body against a rigid one).
# CHOSEN (see models/solenoid_injector.yaml for the reasons): armature 2.5 g, pin with ball
# 1.5 g, stroke 80 um, valve spring 35 N + 20 kN/m, armature spring 5 N + 5 kN/m with 5 N s/m
# fuel drag, ball 0.9 mm on a 120 deg seat with a 0.5 mm bore, valve chamber 2 mm3; the
# holder's pressure load on 3 mm2, 0.7 of critical damping; 20 mm of iron in saturation per
# branch (not in the paper).
circuit: control_valve
description: control valve (ball, pin, armature) with its solenoid
parameters:
  stroke: {default: 80 um, description: pin stroke to its stop, min: 0}
  spring_preload: {default: 35 N, description: valve spring preload}
  air_gap: {default: 185 um, description: "solenoid air gaps with the armature at rest (calibrated: [Table3-L, Table3-L-measured])", min: 0}
  p_start: {default: 140 MPa, description: initial pressure of the valve chamber}
ports:
  inlet: vch.port            # the valve chamber, fed through hole A (hydraulic)
  outlet: valve.b            # to the leakage/return chamber (hydraulic)
  body_load: stretch_c.port  # the fuel pressure that loads the valve-stop holder (hydraulic)
  p: coil.p                  # coil + (electrical)
  n: coil.n                  # coil - (electrical)
  ground: arm_spring.flange_a  # the injector body (mechanical)
components:
  vch:     {type: chamber, volume: 2 mm^3, p0: "@p_start"}
  valve:   {type: ball_poppet, D_b: 0.9 mm, theta: 60 deg, D_S: 0.5 mm, cd: 0.7}
  coil:
    type: solenoid
    N: 32
    R: 0.3 ohm
    A1: 30 mm^2
    A2: 40 mm^2
    g10: "@air_gap"
    g20: "@air_gap"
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
  valve_spring: {type: spring, k: 20 kN/m, preload: "@spring_preload"}
  pin_stop:     {type: contact, gap: "@stroke", k: 1e8 N/m, c: 600 N*s/m, delta_t: 0.5 um}
  valve_holder: {type: mass, m: 1 g}
  body_c:       {type: spring, k: 4.14e7 N/m}  # calibrated: [Fig12b-140]
  body_c_loss:  {type: damper, c: 300 N*s/m}
  stretch_c:    {type: piston, D_p: 1.954 mm, orientation: -1}
  stator:       {type: fixed}
connections:
  - [vch.port, valve.a]
  - [arm_spring.flange_a, fuel_drag.flange_b]
  - [coil.flange_a, armature.flange, lift_collar.flange_a, arm_spring.flange_b,
     fuel_drag.flange_a]
  - [lift_collar.flange_b, pin.flange, valve.flange, valve_spring.flange_a, pin_stop.flange_a]
  - [pin_stop.flange_b, valve_holder.flange, body_c.flange_a, body_c_loss.flange_a,
     stretch_c.flange]
  - [coil.flange_b, valve_spring.flange_b, body_c.flange_b, body_c_loss.flange_b,
     stator.flange]
