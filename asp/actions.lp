% fras task knowledge: actions, their pre-conditions, causal laws and inertia (§III-B.1).
% step(t) adds the state at t and the actions at t-1 that lead to it: an action at step s takes
% effect at s+1 (the paper's closed_gripper(A,t) :- grasp(A,B,t-1)).

#program step(t).

% --- At most one action per step, among those whose pre-conditions hold (the paper's
% 0 { action(t) : pre-cond(t) } 1). blocked(t) is an external only the long-lived solver sets, to
% switch off steps beyond the horizon it is solving for.
#external blocked(t).
0 { reach_target(A,t-1) : reach_ok(A,t-1);
    grasp(A,B,t-1) : grasp_ok(A,B,t-1);
    pull(A,B,t-1) : pull_ok(A,B,t-1);
    move(A,R,t-1) : lateral(A,R,t-1);
    release(A,t-1) : release_ok(A,t-1) } 1 :- not blocked(t).

% --- Executability constraints (the paper's :- pull(A,B,t), max_height(A,t)) --------------------
% Pulling further is not possible once the force limit stopped the arm.
:- pull(A,B,t-1), max_height(A,t-1).
% Only a gripping jaw can pull or move tissue.
:- pull(A,B,t-1), not in_hand(A,B,t-1).
:- move(A,R,t-1), not closed_gripper(A,t-1).

% --- Causal laws: the expected effects the episode checks after each action ---------------------
% reach brings the tool tip to the grasp point's block point.
reach(A,B,t-1) :- reach_target(A,t-1), target(A,B).
at(A,B,t) :- reach(A,B,t-1).
% grasp closes the jaw on the tissue at the block.
closed_gripper(A,t) :- grasp(A,B,t-1).
in_hand(A,B,t) :- grasp(A,B,t-1).
% pulling up h (§III-B.3) exposes the ROI.
visible_roi(t) :- pull(A,B,t-1).
% the lateral move at the current height over the ROI block exposes it (Scenario B, Fig. 4); the
% tissue stays in hand and the tool is then over the ROI block.
visible_roi(t) :- move(A,R,t-1), above_roi(R).
at(A,R,t) :- move(A,R,t-1).

% --- Inertia: a fluent keeps its value unless an action changes it -------------------------------
relocated(A,t-1) :- reach_target(A,t-1).
relocated(A,t-1) :- move(A,R,t-1).
% an opened jaw is drawn back from the tissue: a new grasp starts with a reach.
relocated(A,t-1) :- release(A,t-1).
at(A,B,t) :- at(A,B,t-1), not relocated(A,t-1).
% release opens the jaw: the tissue is let go and the arm may pull again with a new grasp.
closed_gripper(A,t) :- closed_gripper(A,t-1), not release(A,t-1).
in_hand(A,B,t) :- in_hand(A,B,t-1), not release(A,t-1).
max_height(A,t) :- max_height(A,t-1), not release(A,t-1).
visible_roi(t) :- visible_roi(t-1).
% reachable(A,B,t), fixed(B,t) and above_roi(B,t) are fluents of the paper that no action changes
% within a plan: fras reads them at the current step only (reachable/2, fixed/1, above_roi/1), which
% keeps the ground program linear in the number of blocks (asp/baseline/paper.lp carries them on).
