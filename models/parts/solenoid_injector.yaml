# Solenoid common-rail injector, Bosch UNIJET type, after Dongiovanni & Coppo, as one
# assembly: inlet volume and duct to the delivery chamber (1-D pipe), control volume with feed
# hole Z and discharge hole A, the control valve with its solenoid (parts/control_valve.yaml),
# the needle and control piston with the body compliance (parts/needle_piston.yaml), the
# nozzle (parts/nozzle.yaml), and the leakages R_P, R_n into C_T and back through R_T.
# The driver stays outside (it is the ECU's): connect it to the pins p and n.
#
# FROM THE PAPER: holes Z and A through D5–D9 (cavitating_orifice) with Table 1's diameters
# (249, 280 um), inlet radii (r/d 0.22, 0.23) and inlet losses (K_I 0.034, 0.033).
# CALIBRATED: the hole lengths l_z, l_a (not in the text) to Table 1's measured flows, 5.3 and
# 6.5 cm3/s, read as 10 MPa upstream against 4 MPa back pressure (a 6 MPa drop): 1.70 and
# 2.70 mm. Read as a 10 MPa drop (14 MPa upstream), the same flows need holes 8.3 and 10.8 mm
# long (l/d 33 and 38), which no control-valve piece has; docs/validation.md shows both.
# DERIVED FROM GEOMETRY (not tuned): the control volume is the piston's bore (4.3 mm) up to the
# mouth of R_AZ, 0.7 mm above the piston's rest position, on the Z side the annulus outside
# the 2 mm inner face: 11.4 mm2 x 0.7 mm = 8.0 mm3, plus 2 mm3 of feed drilling and recess,
# 10 mm3; on the A side the inner face's 3.1 mm2 under a 0.3 mm recess (3.1 mm3) and the
# drillings of A and R_AZ, 3.5 mm3. As the piston's head rises to its stop (0.49 mm at
# 140 MPa, the stroke and the body's stretch) it sweeps 7.1 mm3 of them (the pistons of
# parts/needle_piston.yaml). Leaks along the guides: piston
# 4.3 mm x 12 mm, needle 4 mm x 12 mm, both 2.5 um annuli.
# CHOSEN (public orders of magnitude for CRI injectors, see models/solenoid_injector.yaml):
# inlet 150 mm3, duct 80 mm x 2 mm (5 mm wall), delivery chamber 120 mm3, C_T 1 cm3, R_T 1 mm;
# ISO 4113 at 40 degC.
circuit: solenoid_injector_assembly
description: solenoid common-rail injector without its driver
parameters:
  p_start: {default: 140 MPa, description: "initial pressure inside the injector: the rail's, also the reference rail pressure p_r0 of D11-D12"}
  p_back: {default: 4 MPa, description: initial sac pressure (cylinder or rate meter)}
  d_z: {default: 249 um, description: feed hole Z diameter (Table 1), min: 0}
  d_a: {default: 280 um, description: discharge hole A diameter (Table 1), min: 0}
  l_z: {default: 1.704 mm, description: "feed hole Z length (calibrated: [Table1-Z])", min: 0}
  l_a: {default: 2.696 mm, description: "discharge hole A length (calibrated: [Table1-A])", min: 0}
  n_holes: {default: 7, description: nozzle holes, min: 1}
  d_hole: {default: 0.14 mm, description: nozzle hole diameter, min: 0}
  duct_damping: {default: 0, description: "numerical viscosity of the duct's cells (pipe cell_damping; 0 none, as validated)", min: 0}
ports:
  inlet: inlet.port       # high-pressure connection (hydraulic)
  return: r_t.b           # leakage and control flow back to the tank (hydraulic)
  cylinder: nozzle.cylinder  # where the holes inject (hydraulic)
  p: valve.p              # solenoid + (electrical)
  n: valve.n              # solenoid - (electrical)
components:
  inlet:   {type: chamber, volume: 150 mm^3, p0: "@p_start"}
  duct:    {type: pipe, L: 80 mm, d: 2 mm, N: 5, wall_thickness: 5 mm, p0: "@p_start",
            cell_damping: "@duct_damping"}
  gallery: {type: chamber, volume: 120 mm^3, p0: "@p_start"}
  z:       {type: cavitating_orifice, d: "@d_z", l: "@l_z", r_d: 0.22, K_I: 0.034}
  cv_z:    {type: chamber, volume: 10 mm^3, p0: "@p_start"}
  cv_a:    {type: chamber, volume: 3.5 mm^3, p0: "@p_start"}
  a:       {type: cavitating_orifice, d: "@d_a", l: "@l_a", r_d: 0.23, K_I: 0.033}
  valve:   {type: subcircuit, file: control_valve.yaml, p_start: "@p_start"}
  c_t:     {type: chamber, volume: 1 cm^3, p0: 1 bar}
  r_t:     {type: orifice, d: 1 mm, cd: 0.7}
  piston:  {type: subcircuit, file: needle_piston.yaml}
  nozzle:  {type: subcircuit, file: nozzle.yaml, p_start: "@p_back", n_holes: "@n_holes",
            d_hole: "@d_hole", p_rail: "@p_start"}
  r_p:     {type: laminar_leak, d: 4.3 mm, gap: 2.5 um, length: 12 mm}
  r_n:     {type: laminar_leak, d: 4.0 mm, gap: 2.5 um, length: 12 mm}
connections:
  - [inlet.port, duct.a, z.a, r_p.a, piston.body_load, valve.body_load]
  - [duct.b, gallery.port, nozzle.gallery, r_n.a, piston.delivery]
  - [z.b, cv_z.port, piston.cv_z]
  - [piston.cv_a, cv_a.port, a.a]
  - [a.b, valve.inlet]
  - [valve.outlet, c_t.port, r_t.a, r_p.b, r_n.b, piston.tank_side]
  - [piston.needle, nozzle.needle]
  - [piston.ground, valve.ground]
report:
  injector:
    nozzle: nozzle.holes
    needle: piston.needle
    control_valve: valve.pin
    control_volume: cv_z
    return: r_t
    control_flow: valve.valve
    leaks: [r_p, r_n]
