"""Post-processing of lab-test and cutting series: pure functions, SI units, no I/O."""
