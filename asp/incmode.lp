% fras task knowledge, run on its own with the clingo CLI:  clingo asp/*.lp ctx.lp
% clingo's incremental mode grounds base and check(0), then step(t) and check(t) for t = 1, 2, ...
% with the external query(t) true only at the newest t, and stops at the first horizon with a plan
% (the optimum at that horizon is reported last). The C++ driver (src/reasoner) runs the same loop
% itself and skips this file.
#include <incmode>.
% Longest plan tried: recovery (C) needs 4 steps (release, reach, grasp, pull); 12 leaves room.
#const imax = 13.
