#include "engine/graph.h"
#include <gtest/gtest.h>
TEST(Graph, Placeholder) {}
