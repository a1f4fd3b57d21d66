% fras task knowledge: the goal and the grasp-point preference (§III-A, §III-B.1).

#program check(t).
% --- Goal: the ROI is visible at the horizon t (the paper's goal constraint on visible_ROI(t)).
#external query(t).
:- query(t), not visible_roi(t), not no_plan(no_admissible_grasp).

#program base.
% --- Grasp-point preference (§III-A), over the plan's grasp point ---------------------------------
% Maximising X is minimising C - X for a constant C: the costs stay non-negative (clasp 5.4's
% multi-shot optimisation can stall on the negative weights of #maximize), and a plan without a
% grasp point (a lateral move) costs nothing.
% objective clearance, priority 2: as far from the APs as needed, i.e. maximise min(clearance, cap);
% cost 255 - clearance. Scenario C's first grasp ignores the APs: this level is off with ignore_aps.
#minimize { 255-X@2,A,B : target(A,B), clearance(B,X), not ignore_aps, objective = clearance }.
% objective paper, priority 2: the paper's #maximize{X : reach(A,B1,t), distance(B1,B2,X,t),
% fixed(B2,t)}, the sum of the distinct distances to the fixed blocks; cost 65535 - sum.
#minimize { 65535-X@2,A,B : target(A,B), ap_distance_sum(B,X), not ignore_aps, objective = paper }.
% priority 1: as close to the ROI as possible, for a faster exposure.
#minimize { X@1,A,B : target(A,B), roi_distance(B,X) }.
% priority 0: equal grasp points are told apart by their grid order, so every run of the same
% context (clingo CLI, C++ driver, prepared Control or not) returns the same plan.
#minimize { (J-1)*N+I@0,A : target(A,b(I,J)), grid(N) }.

#program base.
% The plan as the surgeon reads it: the actions, the recovery decided, or why there is none. The
% grasp point's actions are shown as target(A,B) with reach_target(A,T), grasp_target(A,T) and
% pull_target(A,T), which read reach(A,B,T), grasp(A,B,T) and pull(A,B,T); those of the grasp held
% since the observation are shown with the steps (actions.lp).
#show target/2.
#show reach_target/2.
#show grasp_target/2.
#show pull_target/2.
#show release/2.
#show no_plan/1.
#show lateral(A,R) : lateral(A,0), above_roi(R).
#show regrasp(A) : regrasp(A,0).
