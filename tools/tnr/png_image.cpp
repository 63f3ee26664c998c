// Placeholder (issue 5/6 in progress).
