#pragma once
/// The predictive strategy's side of the loop (reasoner.strategy: predictive): before a grasp is
/// committed, the ASP objective's k best grasp points, as the reasoner ranks them, are simulated
/// with every pull trajectory (src/prediction) and the predictions join the context as facts;
/// asp/predictive.lp chooses. C++ only asks and simulates: the ranking is clingo's (the reasoner
/// planned again with the blocks found so far marked failed), the choice the rules'.

#include "core/context.hpp"
#include "prediction/lookahead.hpp"
#include "reasoner/reasoner.hpp"

#include <string>
#include <vector>

namespace fras::framework {

/// The k grasp points the reasoner would choose, best first, for a new grasp from `context`
/// (nothing held: a held grasp is released, its block not chosen again), after those of `ranked`
/// (the k next ones: ranked is marked failed first). Fewer when fewer are admissible.
std::vector<BlockId> ranked_grasp_points(reasoner::Reasoner& reasoner, Context context, int k,
                                         const std::vector<BlockId>& ranked = {});

/// Whether a decision on `context` commits a new grasp the look-ahead should predict: the ROI is
/// hidden and no arm holds tissue that may still be pulled (a held grasp the force limit stopped
/// or that completed without exposure is released for a new one).
bool needs_lookahead(const Context& context);

/// The look-ahead in words for the trace and the console: how many candidates in how long, and the
/// best predictions (highest visibility, then least force), e.g. "look-ahead: 32 candidates in
/// 412 ms; predicted: (3,4) pull tilted 20° away from the AP 92 % at 0.41 N, (2,3) vertical pull 61 %
/// at 0.50 N, ...".
std::string describe_predictions(const Context& context, double lookahead_ms);

}  // namespace fras::framework
