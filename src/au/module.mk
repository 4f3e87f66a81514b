# SPDX-License-Identifier: Apache-2.0
# au: the Action-Unit engine (src/au/au.h): measurements on the pose-normalised landmarks, sample
# weights by distance and frontality, per-person online weighted k-means ranges, AU and ARKit
# weights, the OpenFace CSV writer. Fixed point, no allocation after au_open.
MODULES += au
au_SRCS := src/au/au.c src/au/au_cfg.c src/au/au_csv.c
au_DEPS := pose posecanon core
au_LDLIBS :=
