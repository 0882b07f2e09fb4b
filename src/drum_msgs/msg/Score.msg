# The beats of a tab, in time order (published latched on /drum/score).
Header header
string title
Beat[] beats
