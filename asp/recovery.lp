% fras task knowledge: what may be done in the state at t, including the failure recovery of
% §IV-A as rules. check(t) is grounded for every state t = 0, 1, ... (with base for t = 0).

#program check(t).

% --- Reach, grasp, pull (Scenario A) -------------------------------------------------------------
% Reach the grasp point with its arm while no arm holds tissue (and the tool is not there yet).
reach_ok(A,t) :- target_arm(A), not at_target(A,t), not closed_gripper(A2,t) : arm(A2).
% Grasp at the grasp point once the tool is there and the jaw is open.
grasp_ok(A,t) :- at_target(A,t), not closed_gripper(A,t).
% Pull the grasped tissue up while the force limit has not stopped the arm.
pull_target_ok(A,t) :- in_hand_target(A,t), not max_height(A,t), not visible_roi(t).
pull_held_ok(A,t) :- in_hand_held(A,t), not max_height(A,t), not visible_roi(t).

% --- Recovery (B): lateral move ------------------------------------------------------------------
% The pull stopped at the force limit (max_height), the grasp is away from the APs and the ROI is
% still hidden: move laterally at the current height over the block above the ROI - unless the
% tool is already there (the move was done, or the grasp itself is over the ROI). One lateral move
% per grasp: after a move that ended (or that the force limit stopped) with the ROI still hidden,
% the arm re-grasps instead. The predictive strategy re-grasps where a new grasp is predicted to
% expose the ROI (prediction_succeeds, asp/predictive.lp), and keeps a grasp that uncovers as much
% as any new one is predicted to (held_best): it neither moves nor re-grasps.
lateral_grasp(A,t) :- in_hand_held(A,t), max_height(A,t), not held_near_ap(A), not visible_roi(t), not moved(A,t),
                      not prediction_succeeds, not held_best.
lateral(A,t) :- lateral_grasp(A,t), not held_over_roi(A), not at_roi(A,t).

% --- Recovery (C) and the other cases: release and grasp elsewhere -------------------------------
% The force limit stopped the arm and no lateral move is left (the grasp is near an AP, or the
% move was already done): release; the new grasp point is then chosen with the full objective,
% never a failed block nor the one just released (admissible/2).
regrasp(A,t) :- in_hand_held(A,t), max_height(A,t), not lateral(A,t), not visible_roi(t), not held_best.
release_ok(A,t) :- regrasp(A,t).
% A jaw closed on nothing is opened before grasping anew.
holding(A,t) :- in_hand_held(A,t).
holding(A,t) :- in_hand_target(A,t).
release_ok(A,t) :- closed_gripper(A,t), not holding(A,t), not visible_roi(t).

#program base.
% --- No admissible plan --------------------------------------------------------------------------
% Decided on the observed state (t = 0; base is ground with check(0)): the ROI is hidden, the
% current grasp can neither be pulled nor moved, and no admissible grasp point is left. Then the
% plan is empty and says why.
progress_possible :- visible_roi(0).
progress_possible :- pull_held_ok(A,0).
progress_possible :- lateral(A,0).
progress_possible :- admissible(A,B).
no_plan(no_admissible_grasp) :- not progress_possible, not held_best.

% --- Why a grasp is released, for the explanation: release_reason(A,B,Case) for the arm A holding
% block B (none: a jaw closed on nothing) in the observed state. near_ap: the force limit stopped
% the pull with the grasp close to an AP (recovery C); predicted_regrasp: a new grasp is predicted
% to expose the ROI (asp/predictive.lp); no_lateral_left: the force limit stopped the arm and the
% lateral move was made or the tool is already over the ROI; empty_jaw: the jaw closed on nothing.
release_reason(A,B,near_ap) :- regrasp(A,0), in_hand(A,B), held_near_ap(A).
release_reason(A,B,predicted_regrasp) :- regrasp(A,0), in_hand(A,B), not held_near_ap(A), prediction_succeeds,
                                         not moved(A,0), not held_over_roi(A), not at_roi(A,0).
release_reason(A,B,no_lateral_left) :- regrasp(A,0), in_hand(A,B), not release_reason(A,B,near_ap),
                                       not release_reason(A,B,predicted_regrasp).
release_reason(A,none,empty_jaw) :- release_ok(A,0), closed_gripper(A,0), not holding(A,0).
#show release_reason/3.
