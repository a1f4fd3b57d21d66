% fras task knowledge: actions, their pre-conditions, causal laws and inertia (§III-B.1).
% step(t) adds the state at t and the actions at t-1 that lead to it: an action at step s takes
% effect at s+1 (the paper's closed_gripper(A,t) :- grasp(A,B,t-1)).
%
% The paper's per-block fluents at(A,B,t) and in_hand(A,B,t) are split in two, so that no step of
% the program names a block: for the grasp point of the observation, per arm (in_hand_held(A,t),
% the tissue still held where the arm grasped it; at_roi(A,t), the tool tip over the block above
% the ROI; domain.lp reads them from the context), and for the plan's grasp point target(A,B) of
% domain.lp (at_target(A,t), in_hand_target(A,t)). The steps are then the same for every grid and
% every context, and the C++ driver grounds them before it knows the observation (asp/prepared.lp).

#program step(t).

% --- At most one action per step, among those whose pre-conditions hold (the paper's
% 0 { action(t) : pre-cond(t) } 1). blocked(t) is an external the C++ driver sets, to switch off
% the steps ground beyond the horizon it is solving for.
#external blocked(t).
0 { reach_target(A,t-1) : reach_ok(A,t-1);
    grasp_target(A,t-1) : grasp_ok(A,t-1);
    pull_target(A,t-1) : pull_target_ok(A,t-1);
    pull_held(A,t-1) : pull_held_ok(A,t-1);
    move_to_roi(A,t-1) : lateral(A,t-1);
    release(A,t-1) : release_ok(A,t-1) } 1 :- not blocked(t).

% --- Executability constraints (the paper's :- pull(A,B,t), max_height(A,t)) --------------------
% Pulling further is not possible once the force limit stopped the arm.
:- pull_held(A,t-1), max_height(A,t-1).
:- pull_target(A,t-1), max_height(A,t-1).

% --- Causal laws: the expected effects the episode checks after each action ---------------------
% expected(T,F): the action at step T makes the observable fluent F hold at T+1; the episode checks
% each shown F against the context sensed after the action (a re-plan when one does not hold), and
% the fluents below follow from it.
% reach brings the tool tip to the grasp point.
expected(t-1,at_target(A)) :- reach_target(A,t-1).
at_target(A,t) :- expected(t-1,at_target(A)).
% grasp closes the jaw on the tissue at the grasp point.
expected(t-1,in_hand_target(A)) :- grasp_target(A,t-1).
closed_gripper(A,t) :- expected(t-1,in_hand_target(A)).
in_hand_target(A,t) :- expected(t-1,in_hand_target(A)).
% release opens the jaw (closed_gripper is not carried on, below).
expected(t-1,jaw_open(A)) :- release(A,t-1).
% pulling up h (§III-B.3) exposes the ROI.
expected(t-1,visible_roi) :- pull_target(A,t-1).
expected(t-1,visible_roi) :- pull_held(A,t-1).
% the lateral move at the current height over the ROI block exposes it (Scenario B, Fig. 4); the
% tissue stays in hand and the tool is then over the ROI block.
expected(t-1,visible_roi) :- move_to_roi(A,t-1).
visible_roi(t) :- expected(t-1,visible_roi).
at_roi(A,t) :- move_to_roi(A,t-1).
% one lateral move per grasp: a move the force limit interrupted is not tried again.
moved(A,t) :- move_to_roi(A,t-1).
#show expected/2.

% --- Inertia: a fluent keeps its value unless an action changes it -------------------------------
relocated(A,t-1) :- reach_target(A,t-1).
relocated(A,t-1) :- move_to_roi(A,t-1).
% an opened jaw is drawn back from the tissue: a new grasp starts with a reach.
relocated(A,t-1) :- release(A,t-1).
at_roi(A,t) :- at_roi(A,t-1), not relocated(A,t-1).
at_target(A,t) :- at_target(A,t-1), not relocated(A,t-1).
% release opens the jaw: the tissue is let go and the arm may pull again with a new grasp.
closed_gripper(A,t) :- closed_gripper(A,t-1), not expected(t-1,jaw_open(A)).
in_hand_held(A,t) :- in_hand_held(A,t-1), not release(A,t-1).
in_hand_target(A,t) :- in_hand_target(A,t-1), not release(A,t-1).
max_height(A,t) :- max_height(A,t-1), not release(A,t-1).
moved(A,t) :- moved(A,t-1), not release(A,t-1).
visible_roi(t) :- visible_roi(t-1).
% reachable(A,B,t), fixed(B,t) and above_roi(B,t) are fluents of the paper that no action changes
% within a plan: fras reads them at the current step only (reachable/2, fixed/1, above_roi/1)
% (asp/baseline/paper.lp carries them on).

% --- The plan in the paper's actions -------------------------------------------------------------
% pull_held(A,T) is the paper's pull(A,B,T) of the block B held since the observation, and
% move_to_roi(A,T) its move(A,R,T) to the block R above the ROI; the grasp point's actions are shown
% as reach_target(A,T) with target(A,B) (goal.lp), which reads reach(A,B,T), and so for grasp and
% pull. The driver reads pull_held/2 and move_to_roi/2 (it grounds the steps before the
% observation); the clingo CLI also prints pull/3 and move/3.
#show pull_held/2.
#show move_to_roi/2.

% --- The recovery the plan carries out, for the episode's account of its re-plans (Scenarios B
% and C of §IV-A): replan_kind(lateral), a lateral move; replan_kind(regrasp), a new grasp after a
% release (of a grasp the force limit stopped, or of a jaw closed on nothing). released(t): some
% arm was released before step t.
released(t) :- release(A,t-1).
released(t) :- released(t-1).
#show replan_kind(lateral) : move_to_roi(A,t-1).
#show replan_kind(regrasp) : grasp_target(A,t-1), released(t-1).
#show pull(A,B,t-1) : pull_held(A,t-1), in_hand(A,B).
#show move(A,R,t-1) : move_to_roi(A,t-1), above_roi(R).
