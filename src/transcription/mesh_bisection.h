// Mesh refinement's one operation on segment edges: split chosen segments of each group
// in two, then split the finer groups' segments wherever a coarser group's node or edge
// would fall inside one, so that the grids stay nested (grid.h: every coarse edge a
// finer edge, every coarse centre a finer node).
#ifndef TTC_SRC_TRANSCRIPTION_MESH_BISECTION_H_
#define TTC_SRC_TRANSCRIPTION_MESH_BISECTION_H_

#include <vector>

#include "src/transcription/grid.h"

namespace ttc {

// `split[g][i]`: bisect segment i of group g (groups coarse to fine, nested). The result
// is nested, on one common unit lattice reduced to its smallest form. Throws
// std::invalid_argument when the sizes do not match or the input is not nested.
std::vector<SegmentEdges> BisectSegments(const std::vector<SegmentEdges>& edges,
                                         const std::vector<std::vector<bool>>& split);

}  // namespace ttc

#endif  // TTC_SRC_TRANSCRIPTION_MESH_BISECTION_H_
