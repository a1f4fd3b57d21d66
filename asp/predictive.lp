% fras task knowledge: the predictive strategy. Before a grasp is committed, the look-ahead
% (src/prediction) simulates the objective's best grasp points with each pull trajectory and
% situation awareness writes what it predicts: predicted(B,T,V,F), block B pulled along trajectory T
% (vertical, tilt20, tilt40, pull_move) ends with V % of P_close visible (where the force limit
% stops it, or at the end), the measured force having reached at most F cN; visibility_threshold_pct(D)
% is δ in %, visible_pct(P) the visibility now in % (rounded down), and prefer_most_visible is set by
% reasoner.prediction_choice: most_visible. Without predictions (the paper's strategy) none of these
% rules fires.

#program base.

% A candidate predicted to expose the ROI (V > δ, Alg. 2 line 6), on an admissible grasp point.
predicted_exposes(B,T) :- predicted(B,T,V,F), visibility_threshold_pct(D), V > D.
prediction_succeeds :- predicted_exposes(B,T), admissible(A,B).

% When some admissible candidate is predicted to succeed, the grasp point is one of them, pulled
% along one trajectory predicted to succeed; otherwise the paper's rules choose, and the pull is
% vertical.
:- prediction_succeeds, target(A,B), not predicted_exposes(B,_).
1 { pull_trajectory(B,T) : predicted_exposes(B,T) } 1 :- prediction_succeeds, target(A,B).
% A new grasp predicted to succeed is preferred to a lateral move of a grasp the force limit stopped:
% recovery.lp's lateral move reads prediction_succeeds, and the stopped grasp is released instead.

% priority 3, above the grasp preference (goal.lp): the least predicted force; equal forces are
% told apart by the grasp preference (priorities 2 to 0).
#minimize { F@3,B,T : pull_trajectory(B,T), predicted(B,T,V,F) }.

% --- prefer_most_visible (reasoner.prediction_choice: most_visible) ------------------------------
% Priority 4, above the force: the most of the ROI predicted visible (cost 100 - V).
#minimize { 100-V@4,B,T : prefer_most_visible, pull_trajectory(B,T), predicted(B,T,V,F) }.
% Where no admissible candidate is predicted to expose the ROI, the grasp is still the one predicted
% to uncover most of it under ε, instead of the paper's rules.
predicted_candidate :- predicted(B,T,V,F), admissible(A,B).
choose_most_visible :- prefer_most_visible, not prediction_succeeds, predicted_candidate.
:- choose_most_visible, target(A,B), not predicted(B,_,_,_).
1 { pull_trajectory(B,T) : predicted(B,T,V,F) } 1 :- choose_most_visible, target(A,B).
% The grasp whose pull ended (max_height: at ε, or at h with the ROI hidden) uncovers as much as any
% admissible candidate is predicted to: keep it (no lateral move, no release, recovery.lp); the plan
% is empty and says why.
predicted_better :- visible_pct(P), predicted(B,T,V,F), admissible(A,B), V > P.
held_best :- prefer_most_visible, not prediction_succeeds, in_hand_held(A,0), max_height(A,0),
             not visible_roi(0), not predicted_better.
no_plan(best_predicted_held) :- held_best.

#show pull_trajectory/2.
