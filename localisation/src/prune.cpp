// Placeholder: pruning (issue 7) lands here.
