"""The teaching app: staff demonstrate, teach and watch an activity in a Textual interface.

Importing this package imports nothing heavy; :mod:`facilitator.tui.app` (loaded by
``facilitator teach``) brings in Textual, and the learner's scikit-learn loads in a worker.
The modules without Textual (:mod:`~facilitator.tui.datafolder`,
:mod:`~facilitator.tui.demonstration`, :mod:`~facilitator.tui.guidance`,
:mod:`~facilitator.tui.commands`, :mod:`~facilitator.tui.roomplan`) hold the app's logic and
can be used and tested on their own.
"""
