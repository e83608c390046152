"""What a solve hands on: the plan JSON and its schema, the executor's robot steps with the
Lock-Move-Release parameters, and the pictures."""
