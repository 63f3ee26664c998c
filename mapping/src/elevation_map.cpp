// Placeholder: the extended elevation map (issue 5) lands here.
