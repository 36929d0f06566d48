// The main of every GoogleTest binary here: as gtest_main, but a run in which a test was skipped
// and none failed exits 77, which CTest reports as Skipped (acas_add_test sets SKIP_RETURN_CODE),
// so that no skip hides inside a binary that CTest would call Passed.
#include <gtest/gtest.h>

int main(int argc, char** argv) {
  ::testing::InitGoogleTest(&argc, argv);
  const int status = RUN_ALL_TESTS();
  constexpr int kSkipped = 77;
  if (status == 0 && ::testing::UnitTest::GetInstance()->skipped_test_count() > 0) {
    return kSkipped;
  }
  return status;
}
