% reasoner.prediction_choice most_visible after Scenario B's stopped pull (scenario_b.lp): 45 % of
% the ROI is visible and no admissible grasp is predicted to uncover more (the best, (2,4) tilted 20°,
% 45 %): the grasp is kept, neither moved laterally nor released.
grid(4).
block(b(1,1)). block_point(b(1,1),-37,-45,5).
reachable(psm2,b(1,1)).
clearance(b(1,1),30).
roi_distance(b(1,1),65).
ap_distance_sum(b(1,1),192).
block(b(2,1)). block_point(b(2,1),-12,-45,5).
reachable(psm2,b(2,1)).
clearance(b(2,1),30).
roi_distance(b(2,1),60).
ap_distance_sum(b(2,1),145).
block(b(3,1)). block_point(b(3,1),13,-45,5).
reachable(psm2,b(3,1)).
clearance(b(3,1),25).
roi_distance(b(3,1),65).
ap_distance_sum(b(3,1),124).
block(b(4,1)). block_point(b(4,1),38,-45,5).
reachable(psm2,b(4,1)).
fixed(b(4,1)).
clearance(b(4,1),0).
roi_distance(b(4,1),78).
ap_distance_sum(b(4,1),123).
block(b(1,2)). block_point(b(1,2),-37,-15,5).
reachable(psm2,b(1,2)).
clearance(b(1,2),25).
roi_distance(b(1,2),39).
ap_distance_sum(b(1,2),164).
block(b(2,2)). block_point(b(2,2),-12,-15,5).
reachable(psm2,b(2,2)).
fixed(b(2,2)).
clearance(b(2,2),0).
roi_distance(b(2,2),30).
ap_distance_sum(b(2,2),97).
block(b(3,2)). block_point(b(3,2),13,-15,5).
reachable(psm2,b(3,2)).
clearance(b(3,2),25).
roi_distance(b(3,2),39).
ap_distance_sum(b(3,2),94).
block(b(4,2)). block_point(b(4,2),38,-15,5).
reachable(psm2,b(4,2)).
clearance(b(4,2),30).
roi_distance(b(4,2),58).
ap_distance_sum(b(4,2),119).
block(b(1,3)). block_point(b(1,3),-37,15,5).
reachable(psm1,b(1,3)).
clearance(b(1,3),30).
roi_distance(b(1,3),25).
ap_distance_sum(b(1,3),185).
block(b(2,3)). block_point(b(2,3),-12,15,5).
reachable(psm1,b(2,3)).
above_roi(b(2,3)).
clearance(b(2,3),25).
roi_distance(b(2,3),0).
ap_distance_sum(b(2,3),133).
block(b(3,3)). block_point(b(3,3),13,15,5).
reachable(psm1,b(3,3)).
fixed(b(3,3)).
clearance(b(3,3),0).
roi_distance(b(3,3),25).
ap_distance_sum(b(3,3),104).
block(b(4,3)). block_point(b(4,3),38,15,5).
reachable(psm1,b(4,3)).
clearance(b(4,3),25).
roi_distance(b(4,3),50).
ap_distance_sum(b(4,3),143).
block(b(1,4)). block_point(b(1,4),-37,45,5).
reachable(psm1,b(1,4)).
clearance(b(1,4),30).
roi_distance(b(1,4),39).
ap_distance_sum(b(1,4),240).
block(b(2,4)). block_point(b(2,4),-12,45,5).
reachable(psm1,b(2,4)).
clearance(b(2,4),30).
roi_distance(b(2,4),30).
ap_distance_sum(b(2,4),202).
block(b(3,4)). block_point(b(3,4),13,45,5).
reachable(psm1,b(3,4)).
clearance(b(3,4),30).
roi_distance(b(3,4),39).
ap_distance_sum(b(3,4),188).
block(b(4,4)). block_point(b(4,4),38,45,5).
reachable(psm1,b(4,4)).
clearance(b(4,4),30).
roi_distance(b(4,4),58).
ap_distance_sum(b(4,4),207).
closed_gripper(psm1).
at(psm1,b(1,3)).
in_hand(psm1,b(1,3)).
max_height(psm1).
predicted(b(2,3),vertical,40,30).
predicted(b(2,4),tilt20,45,50).
visibility_threshold_pct(70).
visible_pct(45).
prefer_most_visible.
