# analysis/analysis.mk: the literate analyses -> drivers, data, figures.
# Included by the top-level Makefile (plain source, not tangled); uses its
# B, CC, ALL_CFLAGS, ALL_LDFLAGS, LDLIBS, STATIC, CLI and $(B)/.deps-report.
#
# An analysis is one noweb document analysis/NAME.nw, registered at the end
# of this file with the paper's figures it draws and, optionally, files of
# other analyses its driver or figures use:
#     $(eval $(call ss_analysis,NAME,NN NN ...[,EXTRA PREREQUISITES]))
# e.g. $(eval $(call ss_analysis,compare,09 10,$(friction_DIR)/linestyles.gp))
# (register it after the analysis whose $(NAME_DIR) it names).  Registration
# order is chapter order in the report (doc/doc.mk).
#
# Root chunks are named after the files they produce (STYLE.md); every root
# whose name looks like a file name (no blanks, an extension: <<fig07.gp>>,
# <<friction.c>>) is tangled to $(B)/analysis/NAME/ by its own rule, C and
# headers with #line directives (notangle -L) that point back at the .nw.
# Header roots (<<NAME.h>>) of any analysis go to $(B)/analysis/include/,
# shared by every driver (analysis/support.nw defines analysis.h there).
# By convention:
#   NAME.c    optional C driver, linked with $(STATIC) and $(LDLIBS), run in
#             $(B)/analysis/NAME/ with no arguments; writes its data files
#             and NAME-values.tex, the \newcommand definitions of every number
#             the chapter's prose quotes.  Its success is the stamp NAME.run.
#   NAME.sh   optional shell driver, run after NAME.c with the CLI's path in
#             $STICKSLIP (the CLI becomes a prerequisite).
#   figNN.gp  gnuplot script of figure NN: set terminal cairolatex and
#             set output 'figNN.tex' (gnuplot also writes figNN.pdf); may
#             load the analysis's other *.gp roots and read its data.
# Products:
#   $(B)/analysis/NAME/figNN.tex + figNN.pdf   the figure, \input by the report
#   $(B)/figures/figNN.pdf                     the figure as a PDF of its own
#   $(B)/doc/NAME.tex                          the woven chapter (doc/doc.mk)
#
# Every product of NAME.nw depends on NAME.nw and its appendix parts
# analysis/KIND-NAME.nw alone (and on the library, the
# headers it includes, the CLI where it uses it, and the extra prerequisites
# it was registered with), so touching one .nw rebuilds only its own files;
# touching analysis/support.nw rebuilds every driver, which all include
# analysis.h.  A tangled file is compared with cpif before it is replaced
# and then touched: without the touch an unchanged file would stay older than
# its .nw and be tangled again on every run (`make -q` would never succeed).

SS_AN   := $(B)/analysis
SS_AN_INC := $(SS_AN)/include
SS_FIGS := $(B)/figures

ANALYSES :=
ANALYSIS_HEADERS :=
ANALYSIS_DRIVERS :=
ANALYSIS_FIGURES :=
ANALYSIS_PRODUCTS :=

# The appendices hold what is not about the model, one per kind (KIND):
# run (main programs and run harnesses), io (reading and writing data files), gp (gnuplot scripts, frames and line
# styles), tex (the numbers quoted in the text).  An analysis NAME may put
# its chunks of kind KIND in analysis/KIND-NAME.nw; NAME's files are tangled
# from analysis/NAME.nw and these parts together, so a chunk used in NAME.nw
# may be defined in a part (and its chunk names must not clash with
# another analysis's: the report weaves all files as one document).
# analysis/appendix-KIND.nw opens the appendix of kind KIND.
# A gnuplot root (*.gp) is remade when NAME.nw or its gp part changes, any
# other root when NAME.nw or its run, io or tex parts change: figure scripts
# use only the gp part's chunks, drivers and headers never use them, so
# restyling a figure does not re-run its chapter's driver.
APPENDIX_KINDS := run gp io tex
ss_parts = $(wildcard $(APPENDIX_KINDS:%=analysis/%-$(1).nw))

# Root chunks of analysis/$(1).nw and its parts that name files (read by
# sed, so that the rules exist before noweb is installed by
# $(B)/.deps-report).
ss_roots = $(sort $(shell sed -n \
    's/^<<\([^[:space:]<>]*\.[A-Za-z0-9]*\)>>=[[:space:]]*$$/\1/p' \
    analysis/$(1).nw $(call ss_parts,$(1)) 2>/dev/null))

# A page exactly the size of the figure, for $(B)/figures/figNN.pdf.  The
# preamble is the report's (doc/report.tex) as far as labels need it.
ss_figpage = '\documentclass[11pt]{article}' \
    '\usepackage[T1]{fontenc}\usepackage{lmodern}' \
    '\usepackage{amsmath,amssymb,graphicx,color}' \
    '\begin{document}' \
    '\setbox0=\hbox{\input{$(1)}}' \
    '\pdfpagewidth=\wd0 \pdfpageheight=\dimexpr\ht0+\dp0\relax' \
    '\hoffset=-1in \voffset=-1in \shipout\box0' \
    '\end{document}'

# $(call ss_analysis,NAME,FIGURE NUMBERS,EXTRA PREREQUISITES)
define ss_analysis
ANALYSES += $(1)
$(1)_DIR   := $$(SS_AN)/$(1)
$(1)_NW    := analysis/$(1).nw $$(call ss_parts,$(1))
$(1)_NW_GP := $$(filter analysis/$(1).nw analysis/gp-$(1).nw,$$($(1)_NW))
$(1)_NW_C  := $$(filter-out analysis/gp-$(1).nw,$$($(1)_NW))
$(1)_ROOTS := $$(call ss_roots,$(1))
$(1)_FILES := $$(addprefix $$($(1)_DIR)/,$$(filter-out %.h,$$($(1)_ROOTS)))
$(1)_HDRS  := $$(addprefix $$(SS_AN_INC)/,$$(filter %.h,$$($(1)_ROOTS)))
$(1)_GPLIB := $$(addprefix $$($(1)_DIR)/,\
    $$(filter-out fig%.gp,$$(filter %.gp,$$($(1)_ROOTS))))
$(1)_DATA  := $$(addprefix $$($(1)_DIR)/,\
    $$(filter-out %.c %.h %.gp %.sh,$$($(1)_ROOTS)))
$(1)_FIGTEX := $$(foreach n,$(2),$$($(1)_DIR)/fig$$(n).tex $$($(1)_DIR)/fig$$(n).pdf)
$(1)_FIGPDF := $$(foreach n,$(2),$$(SS_FIGS)/fig$$(n).pdf)
$(1)_RUN   := $$(if $$(filter $(1).c $(1).sh,$$($(1)_ROOTS)),$$($(1)_DIR)/$(1).run)
$(1)_RUNCMD :=
$(1)_RUNDEP :=
ANALYSIS_HEADERS  += $$($(1)_HDRS)
ANALYSIS_FIGURES  += $$($(1)_FIGPDF)
ANALYSIS_PRODUCTS += $$($(1)_RUN) $$($(1)_FIGTEX)

$$(filter %.gp,$$($(1)_FILES)): $$($(1)_NW_GP)
$$(filter-out %.gp,$$($(1)_FILES)): $$($(1)_NW_C)
$$($(1)_FILES): $$($(1)_DIR)/%: | $$(B)/.deps-report
	@mkdir -p $$(@D)
	notangle $$(if $$(filter %.c,$$*),-L) -R$$* $$($(1)_NW) >$$@.tangled
	@cpif $$@ <$$@.tangled && rm -f $$@.tangled && touch $$@

$$($(1)_HDRS): $$(SS_AN_INC)/%: $$($(1)_NW_C) | $$(B)/.deps-report
	@mkdir -p $$(@D)
	notangle -L -R$$* $$($(1)_NW) >$$@.tangled
	@cpif $$@ <$$@.tangled && rm -f $$@.tangled && touch $$@

ifneq ($$(filter $(1).c,$$($(1)_ROOTS)),)
ANALYSIS_DRIVERS += $$($(1)_DIR)/$(1).o
$$($(1)_DIR)/$(1).o: $$($(1)_DIR)/$(1).c | $$(B)/.deps-build
	$$(CC) $$(ALL_CFLAGS) -I$$(SS_AN_INC) -c $$< -o $$@
$$($(1)_DIR)/$(1): $$($(1)_DIR)/$(1).o $$(STATIC)
	$$(CC) $$(ALL_LDFLAGS) -o $$@ $$< $$(STATIC) $$(LDLIBS)
$(1)_RUNCMD := ./$(1)
$(1)_RUNDEP := $$($(1)_DIR)/$(1)
endif
ifneq ($$(filter $(1).sh,$$($(1)_ROOTS)),)
$(1)_RUNCMD := $$(if $$($(1)_RUNCMD),$$($(1)_RUNCMD) && )STICKSLIP=$$(abspath $$(CLI)) sh ./$(1).sh
$(1)_RUNDEP += $$($(1)_DIR)/$(1).sh $$(CLI)
endif
ifneq ($$($(1)_RUN),)
$$($(1)_RUN): $$($(1)_RUNDEP) $$($(1)_DATA) $(3)
	cd $$($(1)_DIR) && $$($(1)_RUNCMD)
	@touch $$@
endif

$$($(1)_DIR)/fig%.tex $$($(1)_DIR)/fig%.pdf: $$($(1)_DIR)/fig%.gp \
    $$($(1)_GPLIB) $$($(1)_RUN) $(3)
	cd $$($(1)_DIR) && gnuplot fig$$*.gp

$$($(1)_FIGPDF): $$(SS_FIGS)/fig%.pdf: $$($(1)_DIR)/fig%.tex $$($(1)_DIR)/fig%.pdf
	@mkdir -p $$(@D)
	@printf '%s\n' $$(call ss_figpage,fig$$*) >$$($(1)_DIR)/page-fig$$*.tex
	cd $$($(1)_DIR) && pdflatex -interaction=batchmode -halt-on-error \
	    page-fig$$*.tex >/dev/null || { cat page-fig$$*.log; exit 1; }
	cp $$($(1)_DIR)/page-fig$$*.pdf $$@
endef

# Registered analyses, in chapter order: one line each.  support (the
# drivers' shared header and check-cli.sh) is registered first, so that the
# others can name its files, and woven among the appendices (doc/doc.mk);
# the findings are the first chapter.
$(eval $(call ss_analysis,support,))
$(eval $(call ss_analysis,findings,))
$(eval $(call ss_analysis,model,))
$(eval $(call ss_analysis,errata,))
$(eval $(call ss_analysis,jt,JT))
$(eval $(call ss_analysis,friction,01 06 07 08))
$(eval $(call ss_analysis,piecewise,02 03 04 05,$(friction_DIR)/linestyles.gp $(support_DIR)/check-cli.sh))
$(eval $(call ss_analysis,cycles,RM BD))
$(eval $(call ss_analysis,compare,09 10 11 12,$(friction_DIR)/linestyles.gp $(support_DIR)/check-cli.sh))
$(eval $(call ss_analysis,damping,13 14 15,$(friction_DIR)/linestyles.gp $(support_DIR)/check-cli.sh))
$(eval $(call ss_analysis,workprecision,WP1 WP2 WP3,$(B)/bench/report/bench.stamp))
$(eval $(call ss_analysis,opmap,OM OS))

figures: $(ANALYSIS_FIGURES)

# The benchmark's data are made by the stiff suite's program; its object is
# named as a target by its .d file after the first build, so make must not
# delete it as an intermediate, or a second `make report' would rebuild it.
.SECONDARY: $(B)/obj/tests/test_stiff.o

# Shared headers exist before any driver is compiled; after the first
# compilation the drivers' .d files say which headers each one includes.
$(ANALYSIS_DRIVERS): | $(ANALYSIS_HEADERS)

# Header dependencies of the drivers (gcc -MMD via ALL_CFLAGS).
-include $(wildcard $(SS_AN)/*/*.d)
