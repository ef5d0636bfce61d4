# Topic types. Filled in by the DDS dataflow work (issue 3).
