"""`aek export`: the plan as C tables with a portable C runtime, and the host build of that C
for software-in-the-loop runs and for the C runtime's tests."""
