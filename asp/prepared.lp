% fras task knowledge for the C++ driver's prepared solver (src/reasoner, reasoner.prepare_ahead):
% while the arms move, the driver grounds check(0) and the steps 1..4 (actions.lp, recovery.lp,
% goal.lp) before it knows the next observation, and grounds base with the observation when the
% plan is asked for. Since no step names a block, the steps read from base only these atoms,
% declared external here so that they can be ground first; base then defines them by its rules
% (an external defined by a rule is external no more) or leaves them false.
% The clingo CLI (clingo asp/*.lp ctx.lp) never grounds part interface: it adds nothing there.
% A rule added to step(t) or check(t) that reads another atom of base needs its external here, or
% the prepared solver drops it silently (the test Reasoner.ControlPreparedAheadPlansAsOneBuiltInTheCall
% compares it with a solver that grounds everything at once, in each state these atoms describe).
#program interface.
#external arm(psm1).                        % the two arms (facts of base)
#external arm(psm2).
#external target_arm(A) : arm(A).           % the plan's grasp point is A's (domain.lp)
#external at_target(A,0) : arm(A).          % the tool is at the grasp point already
#external closed_gripper(A,0) : arm(A).     % the observed arm state at t = 0 (domain.lp)
#external max_height(A,0) : arm(A).
#external moved(A,0) : arm(A).
#external in_hand_held(A,0) : arm(A).
#external at_roi(A,0) : arm(A).
#external held_near_ap(A) : arm(A).         % the observed grasp point is close to APs
#external held_over_roi(A) : arm(A).        % the observed grasp point is over the ROI
#external visible_roi(0).
#external no_plan(no_admissible_grasp).     % recovery.lp: nothing admissible is left
#external prediction_succeeds.              % predictive.lp: a new grasp is predicted to expose the ROI
#external held_best.                        % predictive.lp: the stopped grasp is kept
#external no_plan(best_predicted_held).
