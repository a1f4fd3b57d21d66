% Baseline: the paper's encoding, reconstructed literally from §III-B.1, so that fras's speed is
% compared on the same decision problem. Run on its own:
%   clingo asp/baseline/paper.lp ctx.lp
% What makes it the paper's: every fluent carries the time step, including the block positions,
% and distance(B1,B2,X,t) is ground in ASP for every pair of blocks at every time step; the grasp
% preference is the paper's #maximize{X : reach(A,B1,t), distance(B1,B2,X,t), fixed(B2,t)}, with
% the ROI distance minimised at lower priority (docs/architecture.md, "Grasp-point preference"). Distances are whole
% mm, rounded Euclidean distances between the whole-mm block points (block_point/4); the integer
% square root is found by a bounded search (no arithmetic function for it in ASP).
% The action model and the recovery conditions are the ones of asp/*.lp, written per time step.
#include <incmode>.
#const imax = 13.

#program base.
arm(psm1). arm(psm2).

% Fluents observed by situation awareness: external atoms of the current step.
#external reachable(A,B) : arm(A), block(B).
#external fixed(B) : block(B).
#external above_roi(B) : block(B).
#external failed(B) : block(B).
#external closed_gripper(A) : arm(A).
#external at(A,B) : arm(A), block(B).
#external in_hand(A,B) : arm(A), block(B).
#external max_height(A) : arm(A).
#external visible_roi.
#external ignore_aps.

reachable(A,B,0) :- reachable(A,B), arm(A), block(B).
fixed(B,0) :- fixed(B), block(B).
above_roi(B,0) :- above_roi(B), block(B).
closed_gripper(A,0) :- closed_gripper(A), arm(A).
at(A,B,0) :- at(A,B), arm(A), block(B).
in_hand(A,B,0) :- in_hand(A,B), arm(A), block(B).
max_height(A,0) :- max_height(A), arm(A).
visible_roi(0) :- visible_roi.
position(B,X,Y,Z,0) :- block_point(B,X,Y,Z).
failed(B,0) :- failed(B), block(B).
stopped(B,0) :- in_hand(A,B), max_height(A).

#program step(t).
% Inertia of every fluent, the block positions included.
reachable(A,B,t) :- reachable(A,B,t-1).
fixed(B,t) :- fixed(B,t-1).
above_roi(B,t) :- above_roi(B,t-1).
position(B,X,Y,Z,t) :- position(B,X,Y,Z,t-1).
failed(B,t) :- failed(B,t-1).
stopped(B,t) :- stopped(B,t-1).
at(A,B,t) :- at(A,B,t-1), not reach(A,_,t-1), not move(A,_,t-1).
closed_gripper(A,t) :- closed_gripper(A,t-1), not release(A,t-1).
in_hand(A,B,t) :- in_hand(A,B,t-1), not release(A,t-1).
max_height(A,t) :- max_height(A,t-1), not release(A,t-1).
visible_roi(t) :- visible_roi(t-1).

% Choice rule: at most one action per step among those whose pre-conditions hold.
0 { reach(A,B,t-1) : reachable(A,B,t-1), not fixed(B,t-1), not failed(B,t-1), not stopped(B,t-1),
                     not at(A,B,t-1), not closed_gripper(psm1,t-1), not closed_gripper(psm2,t-1);
    reach(A,B,t-1) : reachable(A,B,t-1), fixed(B,t-1), ignore_aps, not failed(B,t-1),
                     not stopped(B,t-1), not at(A,B,t-1), not closed_gripper(psm1,t-1),
                     not closed_gripper(psm2,t-1);
    grasp(A,B,t-1) : at(A,B,t-1), not closed_gripper(A,t-1), not fixed(B,t-1), not failed(B,t-1),
                     not stopped(B,t-1);
    grasp(A,B,t-1) : at(A,B,t-1), not closed_gripper(A,t-1), fixed(B,t-1), ignore_aps,
                     not failed(B,t-1), not stopped(B,t-1);
    pull(A,B,t-1) : in_hand(A,B,t-1), not visible_roi(t-1);
    move(A,R,t-1) : in_hand(A,B,t-1), max_height(A,t-1), not fixed(B,t-1), above_roi(R,t-1), R != B,
                    not at(A,R,t-1), not visible_roi(t-1);
    release(A,t-1) : closed_gripper(A,t-1), not visible_roi(t-1) } 1.

% Executability constraints.
:- pull(A,B,t-1), max_height(A,t-1).
:- release(A,t-1), in_hand(A,B,t-1), not max_height(A,t-1).
:- release(A,t-1), in_hand(A,B,t-1), max_height(A,t-1), not fixed(B,t-1), above_roi(R,t-1), R != B,
   not at(A,R,t-1).

% Causal laws.
at(A,B,t) :- reach(A,B,t-1).
at(A,R,t) :- move(A,R,t-1).
closed_gripper(A,t) :- grasp(A,B,t-1).
in_hand(A,B,t) :- grasp(A,B,t-1).
visible_roi(t) :- pull(A,B,t-1).
visible_roi(t) :- move(A,R,t-1), above_roi(R,t-1).
% The observable effects the episode checks after each action (expected/2, as asp/actions.lp).
#show expected(t-1,at(A,B)) : reach(A,B,t-1).
#show expected(t-1,in_hand(A,B)) : grasp(A,B,t-1).
#show expected(t-1,jaw_open(A)) : release(A,t-1).
#show expected(t-1,visible_roi) : pull(A,B,t-1).
#show expected(t-1,visible_roi) : move(A,R,t-1).

% distance(B1,B2,X,t): the rounded Euclidean distance X of the block points at t, for every pair:
% X = round(sqrt(D2)) <=> X*X - X < D2 <= X*X + X, searched between L1/2 and L1 (|.|_2 >= |.|_1/sqrt 3).
distance(B1,B2,X,t-1) :- position(B1,X1,Y1,Z1,t-1), position(B2,X2,Y2,Z2,t-1),
                         D2 = (X1-X2)**2 + (Y1-Y2)**2 + (Z1-Z2)**2,
                         X = (|X1-X2| + |Y1-Y2| + |Z1-Z2|)/2 .. |X1-X2| + |Y1-Y2| + |Z1-Z2|,
                         X*X - X < D2, D2 <= X*X + X.

% Grasp-point preference: the paper's statement, and the ROI distance at lower priority.
#maximize { X@2 : reach(A,B1,t-1), distance(B1,B2,X,t-1), fixed(B2,t-1), not ignore_aps }.
#minimize { X@1 : reach(A,B1,t-1), distance(B1,B2,X,t-1), above_roi(B2,t-1) }.

#program check(t).
#external query(t).
% Goal: the ROI is visible at the horizon.
:- query(t), not visible_roi(t).

#program base.
% Why a grasp the force limit stopped is released, for the explanation (release_reason/3 as in
% asp/recovery.lp): close to an AP (recovery C), or away from the APs with no lateral move left.
release_reason(A,B,near_ap) :- in_hand(A,B), max_height(A), fixed(B).
release_reason(A,B,no_lateral_left) :- in_hand(A,B), max_height(A), not fixed(B).
#show release_reason/3.
#show reach/3.
#show grasp/3.
#show pull/3.
#show move/3.
#show release/2.
