# Paper preset (docs/MODEL.md §0 and §8): the switches that reproduce Section 3's figures.
# Each scenario still sets `coupling` (fixed_base | none | km) as its figure needs.
coupling: none
hull_added_mass_coriolis: false
vehicle_buoyancy: trim
link_buoyancy: neutral
N: 1.0
