# The book: the READMEs and the executed tutorial notebooks as a static site.
# Build it with `make book` (notebooks/book.py stages the pages into out/book/src and sets
# AMOEBA_BOOK_SRC); the notebooks are rendered from their stored outputs, not re-executed.
site_name: amoeba-bullet
site_description: AMOEBA-I, shape-shifting path planning, in PyBullet - the course
docs_dir: !ENV [AMOEBA_BOOK_SRC, out/book/src]
site_dir: out/book/site
use_directory_urls: false
theme:
  name: material
  font: false        # no web fonts: the book builds and reads offline
  features:
    - navigation.sections
nav:
  - Home: index.md
  - Course:
      - Overview: notebooks/index.md
      - 1. Robot and configurations: notebooks/01_robot_and_configurations.ipynb
      - 2. Scene and scanner: notebooks/02_scene_and_scanner.ipynb
      - 3. Point clouds: notebooks/03_point_clouds.ipynb
      - 4. Reaching The Goal: notebooks/04_reaching_the_goal.ipynb
      - 5. Accessibility to Narrow Space: notebooks/05_narrow_space.ipynb
      - 6. Boundary Following: notebooks/06_boundary_following.ipynb
      - 7. Reconfiguration Memory: notebooks/07_reconfiguration_memory.ipynb
      - 8. Oracle and baselines: notebooks/08_oracle_and_baselines.ipynb
      - 9. Reproducing Figs. 9-11: notebooks/09_reproducing_figs_9_11.ipynb
      - 10. Your own planner: notebooks/10_your_own_planner.ipynb
  - Planner package: planner.md
extra_javascript:   # MathJax typesets the $...$ of the READMEs and the notebooks; a local copy
  # (MathJax 2 from the jupyter-server-mathjax package, staged by book.py): no network needed
  - javascripts/mathjax-config.js
  - javascripts/mathjax/MathJax.js
markdown_extensions:
  - pymdownx.arithmatex:
      generic: true
  - md_in_html
plugins:
  - mkdocs-jupyter:
      execute: false
      include_source: true
      remove_tag_config:
        remove_input_tags:
          - hide-input
