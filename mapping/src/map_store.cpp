// Placeholder: the map store (issue 7) lands here.
