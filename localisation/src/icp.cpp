// Placeholder: the ICP (issue 6) lands here.
