% Every reachable block is fixed, the only free block (2,2) is out of reach.
% Expected: no plan, no admissible grasp.
grid(3).
block(b(1,1)). block_point(b(1,1),-33,-40,5).
reachable(psm2,b(1,1)).
fixed(b(1,1)).
clearance(b(1,1),0).
roi_distance(b(1,1),52).
ap_distance_sum(b(1,1),487).
block(b(2,1)). block_point(b(2,1),0,-40,5).
reachable(psm2,b(2,1)).
fixed(b(2,1)).
clearance(b(2,1),0).
roi_distance(b(2,1),40).
ap_distance_sum(b(2,1),252).
block(b(3,1)). block_point(b(3,1),33,-40,5).
reachable(psm2,b(3,1)).
fixed(b(3,1)).
clearance(b(3,1),0).
roi_distance(b(3,1),52).
ap_distance_sum(b(3,1),487).
block(b(1,2)). block_point(b(1,2),-33,0,5).
reachable(psm1,b(1,2)).
fixed(b(1,2)).
clearance(b(1,2),0).
roi_distance(b(1,2),33).
ap_distance_sum(b(1,2),235).
block(b(2,2)). block_point(b(2,2),0,0,5).
above_roi(b(2,2)).
clearance(b(2,2),30).
roi_distance(b(2,2),0).
ap_distance_sum(b(2,2),125).
block(b(3,2)). block_point(b(3,2),33,0,5).
reachable(psm1,b(3,2)).
fixed(b(3,2)).
clearance(b(3,2),0).
roi_distance(b(3,2),33).
ap_distance_sum(b(3,2),235).
block(b(1,3)). block_point(b(1,3),-33,40,5).
reachable(psm1,b(1,3)).
fixed(b(1,3)).
clearance(b(1,3),0).
roi_distance(b(1,3),52).
ap_distance_sum(b(1,3),487).
block(b(2,3)). block_point(b(2,3),0,40,5).
reachable(psm1,b(2,3)).
fixed(b(2,3)).
clearance(b(2,3),0).
roi_distance(b(2,3),40).
ap_distance_sum(b(2,3),252).
block(b(3,3)). block_point(b(3,3),33,40,5).
reachable(psm1,b(3,3)).
fixed(b(3,3)).
clearance(b(3,3),0).
roi_distance(b(3,3),52).
ap_distance_sum(b(3,3),487).
