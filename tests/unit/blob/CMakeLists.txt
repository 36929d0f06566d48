# blob tests
