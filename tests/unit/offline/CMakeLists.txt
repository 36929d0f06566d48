# offline tests
