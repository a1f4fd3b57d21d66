% fras task knowledge: the goal and the grasp-point preference (§III-A, §III-B.1).

#program check(t).
% --- Goal: the ROI is visible at the horizon t (the paper's goal constraint on visible_ROI(t)).
#external query(t).
:- query(t), not visible_roi(t), not no_plan(no_admissible_grasp), not no_plan(best_predicted_held).

#program base.
% --- Grasp-point preference (§III-A), over the plan's grasp point ---------------------------------
% Maximising X is minimising C - X for a constant C: the costs stay non-negative (clasp 5.4's
% multi-shot optimisation can stall on the negative weights of #maximize), and a plan without a
% grasp point (a lateral move) costs nothing.
% objective clearance, priority 2: as far from the APs as needed, i.e. maximise min(clearance, cap);
% cost 255 - clearance. Scenario C's first grasp ignores the APs: this level is off with ignore_aps.
grasp_cost(A,B,2,255-X) :- admissible(A,B), clearance(B,X), not ignore_aps, objective = clearance.
% objective paper, priority 2: the paper's #maximize{X : reach(A,B1,t), distance(B1,B2,X,t),
% fixed(B2,t)}, the sum of the distinct distances to the fixed blocks; cost 65535 - sum.
grasp_cost(A,B,2,65535-X) :- admissible(A,B), ap_distance_sum(B,X), not ignore_aps, objective = paper.
% priority 1: as close to the ROI as possible, for a faster exposure.
grasp_cost(A,B,1,X) :- admissible(A,B), roi_distance(B,X).
% priority 0: equal grasp points are told apart by their grid order, so every run of the same
% context (clingo CLI, C++ driver, prepared Control or not) returns the same plan.
grasp_cost(A,b(I,J),0,(J-1)*N+I) :- admissible(A,b(I,J)), grid(N).
% grasp_cost(A,B,P,C): the cost at priority P of grasping B with arm A, for every admissible
% candidate; the plan's grasp point pays its own, and the explanation ranks the runner-up by them.
#minimize { C@2,A,B : target(A,B), grasp_cost(A,B,2,C) }.
#minimize { C@1,A,B : target(A,B), grasp_cost(A,B,1,C) }.
#minimize { C@0,A : target(A,B), grasp_cost(A,B,0,C) }.
#show grasp_cost/4.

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
