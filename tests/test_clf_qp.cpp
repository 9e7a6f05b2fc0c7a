// The CLF-QP controller, one update at a time, against the rigid-body plant.
#include "amflat/control/clf_qp.hpp"

#include <gtest/gtest.h>

namespace amflat {
namespace {

TEST(ClfQp, Placeholder) { SUCCEED(); }

}  // namespace
}  // namespace amflat
