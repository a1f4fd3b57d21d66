% fras task knowledge for a caller that chooses the actions itself (the Python environment's
% legal_actions()): the actions executable in the observed state. An action is executable when the
% choice of actions.lp may take it at the first step, that is when its pre-conditions hold at t = 0
% (recovery.lp, actions.lp) and no executability constraint forbids it. The C++ driver grounds base,
% check(0), step(1) and check(1) with this file and no goal, and reads executable/1 as clingo's brave
% consequences (true in some answer set); nothing here decides what is executable, it only names the
% first step's actions of actions.lp as the plan's atoms.

#program step(t).
executable(reach(A,B))   :- t = 1, reach_target(A,0), target(A,B).
executable(grasp(A,B))   :- t = 1, grasp_target(A,0), target(A,B).
executable(pull(A,B))    :- t = 1, pull_target(A,0), target(A,B).
executable(pull(A,B))    :- t = 1, pull_held(A,0), in_hand(A,B).
executable(move(A,R))    :- t = 1, move_to_roi(A,0), above_roi(R).
executable(release(A))   :- t = 1, release(A,0).
% executable_expected(X,F): the fluent F that action X is expected to make hold (expected/2 of
% actions.lp); in an answer set one action at most is taken at step 0, so F is X's.
executable_expected(X,F) :- t = 1, executable(X), expected(0,F).
#show executable/1.
#show executable_expected/2.
