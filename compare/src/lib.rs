//! Scenarios, observables and the comparison harness (in progress: nothing here works yet).
