# Lab-scale conical twin-screw micro-compounder: the machine the study scales down.
# A generic instrument of the Xplore MC 15 / Thermo Haake MiniLab type: vertical
# barrel split along the screws, feed throat on top, two intermeshing conical
# screws whose axes converge toward the die, outlet die below. The study gives
# only the outlet (2 mm); the other values are the published outline dimensions
# of such instruments (screw length, end diameters) or engineering estimates,
# each stated below. SI units: metres; angles in degrees where the key says _deg.
# The geometry module derives the centre distance, the barrel lobes and the axis
# convergence from these values and records every dimension in geometry.json.

# Screw length along its axis. MiniLab-type conical screws are about 110 mm long
# (109.5 mm quoted for the MiniLab); MC 15-type screws are of the same order.
screw_length: 0.110
# Flight-tip (outer) diameter at the feed end (top) and at the tip end (at the die).
# Conical micro-compounder screws taper from about 14 mm to about 5 mm.
screw_tip_diameter_feed: 0.014
screw_tip_diameter_tip: 0.005
# Root (core) diameter. Estimate: channel depth 2.5 mm at the feed end (18 % of
# the diameter, a usual feed-zone depth) falling to 1.0 mm at the tip end, so the
# channel compresses the melt toward the die.
screw_root_diameter_feed: 0.009
screw_root_diameter_tip: 0.003
# Flight pitch (axial distance between neighbouring flights), varying linearly
# along the screw. Estimate: about one feed diameter at the feed end, halved at
# the tip, a moderately compressing conveying screw (about 9.5 turns in total).
pitch_feed: 0.016
pitch_tip: 0.008
# Number of flight starts: single-flighted, as usual for conical compounder screws.
flight_starts: 1
# Flight land width (axial, at the flight tip): estimate 10 % of the local pitch.
flight_width_feed: 0.0016
flight_width_tip: 0.0008
# Flank angle from the radial direction: estimate for a machined trapezoidal
# flight; a non-zero angle also keeps the structured mesh free of vertical walls.
flank_angle_deg: 15.0
# Radial gap between one screw's flight tip and the other screw's root. The
# centre distance follows as (tip + root diameter) / 2 + this gap at every axial
# position (11.7 mm at the feed end, 4.2 mm at the tip end), which is why the axes
# converge. Estimate: 0.2 mm, a usual intermeshing gap for lab compounders.
intermesh_clearance: 0.0002
# Radial gap between flight tip and barrel. Estimate: 0.15 mm (about 1 % of the
# feed diameter, a usual barrel clearance for small twin-screw machines).
barrel_clearance: 0.00015
# co: both screws turn the same way (the common MC 15-type set-up);
# counter: they turn opposite ways (also offered by these instruments).
rotation: co
# Rotation sense of the left screw about its axis pointing toward the die
# (right-hand rule, +1 or -1). The flight handedness is chosen so that each screw
# conveys toward the die for its sense.
left_sense: 1
# Axial gap between the screw tips and the die entrance. Estimate: 1 mm.
tip_gap: 0.001
# Length of the conical die from the barrel end to the outlet. Estimate: 6 mm,
# a short converging die as on micro-compounders.
die_length: 0.006
# Outlet (die exit) diameter: 2 mm, as in the study (2000 um before scaling).
outlet_diameter: 0.002
# Height of the feed throat above the screws' feed end (where the powders are
# inserted). Estimate: 12 mm, a short vertical hopper neck.
throat_height: 0.012
