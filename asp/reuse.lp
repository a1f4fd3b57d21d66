% fras task knowledge for a long-lived solver (re-plan mode reuse of src/reasoner): the observed
% context as external atoms that the driver assigns at each plan, instead of the plain facts of a
% context file. The C++ driver loads this file only in that mode; for the clingo CLI
% (clingo asp/*.lp ctx.lp) it adds nothing, since incremental mode never grounds part reuse.

% --- Observed context: external atoms for the current step --------------------------------------
% Situation awareness (Alg. 2) sets them on the long-lived solver of an episode. Declared over every
% block, with the distances digit by digit, they multiply the atoms of the ground program and every
% solve call pays for them: this is why the default re-plan mode is a fresh solver over the
% observed facts (BENCHMARKS.md).
#program reuse.
#external reachable(A,B) : arm(A), block(B).  % the arm nearest in |y| can reach the block point
#external fixed(B) : block(B).                 % B is close to attachment points (APs)
#external above_roi(B) : block(B).             % the ROI lies under B
#external failed(B) : block(B).                % a grasp at B failed before: never chosen again
#external closed_gripper(A) : arm(A).          % the jaw is closed
#external at(A,B) : arm(A), block(B).          % the tool tip is at B's point
#external in_hand(A,B) : arm(A), block(B).     % the arm holds the tissue at B
#external max_height(A) : arm(A).              % pulling with A is no longer possible (force limit)
#external moved(A) : arm(A).                   % A already moved laterally with its current grasp
#external visible_roi.                         % the ROI is exposed
#external ignore_aps.                          % Scenario C: this grasp selection ignores the APs
% The numbers the grasp preference weighs (clearance/2, roi_distance/2, ap_distance_sum/2 of
% domain.lp), bit by bit.
observed_in_bits.
#external clearance_bit(B,K) : block(B), K = 0..7.
#external roi_distance_bit(B,K) : block(B), K = 0..8.
#external ap_distance_sum_bit(B,K) : block(B), K = 0..15.

#program base.
% --- The grasp-point preference of goal.lp over the binary digits -------------------------------
% Maximising X < 2^n is minimising the weight of the digits of X that are 0; same levels, same
% conditions as goal.lp.
#minimize { 2**K@2,A,B,K : target(A,B), K = 0..7, not clearance_bit(B,K), observed_in_bits, not ignore_aps,
            objective = clearance }.
#minimize { 2**K@2,A,B,K : target(A,B), K = 0..15, not ap_distance_sum_bit(B,K), observed_in_bits,
            not ignore_aps, objective = paper }.
#minimize { 2**K@1,A,B,K : target(A,B), roi_distance_bit(B,K), observed_in_bits }.
