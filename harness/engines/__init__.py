"""Engine adapters: each builds the vehicle in one engine and answers in the paper's coordinates."""
