# make reproduce: every figure at the configured scale (config/config.yaml; default laptop);
#                 after a kill, it resumes (workflow/reproduce.py)
# make test:      the test suite (includes the ci-scale workflow end to end)
# make docs:      docs/figures/ (the paper's figures, PNG) and the README's scorecard, from
#                 results/laptop/ (after make reproduce)
VENV := .venv
STAMP := $(VENV)/.installed

.PHONY: reproduce test docs

$(STAMP): pyproject.toml
	test -x $(VENV)/bin/python || python3 -m venv $(VENV)
	$(VENV)/bin/pip install -e ".[test,interop]"
	touch $@

reproduce: $(STAMP)
	$(VENV)/bin/python workflow/reproduce.py --cores 2

test: $(STAMP)
	$(VENV)/bin/python -m pytest -q

docs: $(STAMP)
	$(VENV)/bin/python -m solver.figures.docs results/laptop docs/figures README.md
