grid(2).
block(b(1,1)). block_point(b(1,1),-25,-30,5). reachable(psm2,b(1,1)). clearance(b(1,1),30). roi_distance(b(1,1),40).
block(b(2,1)). block_point(b(2,1),25,-30,5). fixed(b(2,1)).
block(b(1,2)). block_point(b(1,2),-25,30,5). reachable(psm1,b(1,2)). above_roi(b(1,2)).
block(b(2,2)). block_point(b(2,2),25,30,5). at(psm1,b(1,2)). closed_gripper(psm1). in_hand(psm1,b(1,2)). max_height(psm1).
