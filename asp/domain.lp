% fras task knowledge (§III-B.1 of the paper): domain, observed context and initial state.
% The observation vocabulary is the one core/context.cpp renders (no time argument: it is the
% current step, t = 0); the fluents below carry the time step t. Part base is always ground together
% with check(0) (by clingo's incremental mode and by the C++ driver), so a base rule may read the
% state at t = 0 that check(0) derives (recovery.lp, goal.lp).

#program base.

% Which grasp-point preference to use: clearance (default) or paper (docs/architecture.md, "Grasp-point preference").
#const objective = clearance.

% --- Statics -----------------------------------------------------------------------------------
% arm(A): the two patient-side manipulators; psm1 stands on the +y side, psm2 on the -y side.
arm(psm1). arm(psm2).
% block(B): a candidate grasp point b(I,J) of the N x N grid; given by situation awareness.

% The numbers the grasp preference weighs (whole mm), from the context: clearance(B,X), the
% distance from B to the nearest fixed block, capped; roi_distance(B,X), the distance from B to the
% block above the ROI; ap_distance_sum(B,X), the paper's objective, the sum of the distinct
% distances from B to the fixed blocks (written by the reasoner beside the context).

% --- Initial state: the fluents at t = 0 are the observation ------------------------------------
closed_gripper(A,0) :- closed_gripper(A), arm(A).
max_height(A,0) :- max_height(A), arm(A).
moved(A,0) :- moved(A), arm(A).
visible_roi(0) :- visible_roi.
% The paper's at(A,B,t) and in_hand(A,B,t) for the blocks of the observation, per arm: the tissue
% held at the observed grasp point, with what the recovery rules ask of that point (close to APs,
% over the ROI), and the tool tip over the block above the ROI (situation awareness marks one).
in_hand_held(A,0) :- in_hand(A,B), arm(A), block(B).
held_near_ap(A) :- in_hand(A,B), fixed(B).
held_over_roi(A) :- in_hand(A,B), above_roi(B).
at_roi(A,0) :- at(A,R), arm(A), above_roi(R).

% --- Admissible grasp points ---------------------------------------------------------------------
% A grasp that the force limit stopped (max_height with the tissue in hand) is released by the
% recovery rules; that block is not grasped again in this plan (the episode marks it failed/1).
stopped_grasp(B) :- in_hand(A,B), max_height(A), arm(A), block(B).
% Admissible (§III-A): reachable by the arm and not close to APs, never a failed block.
admissible(A,B) :- reachable(A,B), arm(A), block(B), not fixed(B), not failed(B), not stopped_grasp(B).
% Scenario C (§IV-A): the first grasp selection ignores the APs, so fixed blocks are admissible.
admissible(A,B) :- reachable(A,B), arm(A), block(B), fixed(B), ignore_aps, not failed(B),
                   not stopped_grasp(B).

% --- The grasp point of the plan -----------------------------------------------------------------
% At most one admissible block is the plan's grasp point; the plan reaches and grasps it, and the
% grasp preference (goal.lp) weighs it once, whatever the step of the reach.
{ target(A,B) : admissible(A,B) } 1.
target_arm(A) :- target(A,B).
% The tool may already be at the grasp point (a re-plan after the reach).
at_target(A,0) :- at(A,B), target(A,B).
