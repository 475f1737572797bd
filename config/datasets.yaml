# Datasets manifest: what `grasprepro download --dataset NAME` fetches, and how a
# fetched or hand-placed dataset is verified. Read by grasprepro.data.download.load_manifest.
#
# Per dataset:
#   description   one line
#   source        where the facts below come from
#   format        the reader (cornell, jacquard, multi) that indexes the folder: after the
#                 layout check, `grasprepro download` reports how many images it finds
#   target        folder, relative to the resources folder (resources/datasets/<name>)
#   manual        true: cannot be fetched automatically (registration); only verified
#   instructions  what to do by hand (shown in every error about this dataset)
#   files         list of {name, url, size, md5, archive, extract_to}; url/size/md5 are
#                 null where not established; archive is zip, tar (gz/bz2/xz) or null (a
#                 plain file, placed at target/extract_to/name); extract_to is relative to target.
#                 `manual: true` (with `instructions`) marks a plain file placed by hand: it
#                 is never fetched and not part of the layout check
#   layout        null when not established, else a list of checks, each either
#                 {glob, type (file|dir, default file), companions: {regex on the path
#                 relative to target, paths built from its named groups that must exist}}
#                 or {discover: multi, rectangles}: the multi-object reader's own discovery
#                 (the same function the reader uses) and its total of valid rectangles.
#                 Each states `count` (exact), or `count: null` (not established) with an
#                 explicit `min_count`, a documented lower bound; there is no default.
# Unknown facts are written as explicit nulls with a comment; nothing here is guessed.
version: 1
datasets:

  zenodo-17356618:
    description: The Zenodo record named in the paper's data availability statement
    source: >-
      Paper (PLoS One 20(12): e0337599), Data Availability: https://doi.org/10.5281/zenodo.17356618.
      No public copy of the record's file list could be found offline (searched docs, pages,
      code and issues), so file names, sizes and md5s are not recorded here.
    target: datasets/zenodo-17356618
    manual: true
    instructions: >-
      Open https://zenodo.org/records/17356618, download its files into
      resources/datasets/zenodo-17356618/, and record each file (name, size, md5 as
      listed on the record; URL https://zenodo.org/records/17356618/files/<name>?download=1)
      under datasets.zenodo-17356618 in config/datasets.yaml, with a layout to verify.
    files: []     # not established: the record's file names are unknown here
    layout: null  # not established: the record's contents are unknown here

  cornell:
    description: >-
      Cornell Grasping Dataset, 885 RGB-D images (ids 0100-0949 and 1000-1034, image pcdNNxx
      in folder NN, folders 01..10) of 240 objects; object ids come from z.txt, placed by hand
    source: >-
      Archive names data01..data10.tar.gz from the original download scripts
      (skumra/robotic-grasping utils/get_cornell.sh; each archive unpacks to its folder 01..10).
      The original site http://pr.cs.cornell.edu/grasping/rect_data/data.php is offline
      since 2021 (dougsm/ggcnn issues #35, #40). Mirrors: Wayback Machine snapshot
      2016-04-14 (reported in a public repository README; not verified here), Kaggle
      https://www.kaggle.com/oneoneliu/cornell-grasp (login needed; archive name and
      layout not established), Baidu AI Studio https://aistudio.baidu.com/aistudio/datasetdetail/27422.
      No md5 or size of any archive is established, so the layout below is the check.
      885 images, ids 0100-0949 and 1000-1034 in folders 01..10: public loaders and the
      project's reference notes (the README says ids range over 0000-1034; the GR-AttNet paper's
      "1,035 RGB-D images" counts that range, not the files distributed). z.txt (object ids):
      the second part of the dataset's README (processed data: x.txt, y.txt, z.txt; one z.txt
      line per labelled rectangle: image id, object id 0-281, description, background id).
    format: cornell
    target: datasets/cornell
    manual: false
    instructions: >-
      If the Wayback Machine URLs fail, get the Cornell archives data01..data10.tar.gz
      (or the Kaggle mirror https://www.kaggle.com/oneoneliu/cornell-grasp) by hand and
      unpack them so that resources/datasets/cornell/ holds the folders 01..10 with
      pcdXXXXr.png, pcdXXXX.txt, pcdXXXXcpos.txt and pcdXXXXcneg.txt in each.
    files:
      - name: data01.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data01.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data02.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data02.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data03.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data03.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data04.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data04.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data05.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data05.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data06.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data06.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data07.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data07.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data08.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data08.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data09.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data09.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: data10.tar.gz
        url: https://web.archive.org/web/20160414082648/http://pr.cs.cornell.edu/grasping/rect_data/temp/data10.tar.gz
        size: null   # not established
        md5: null    # not established: the layout check below is the verification
        archive: tar
        extract_to: .
      - name: z.txt
        manual: true   # placed by hand; only object-wise splits need it, so the layout check does not
        url: null      # not established: no public URL of the processed-data files is known
        size: null     # not established
        md5: null      # not established
        archive: null
        extract_to: .
        instructions: >-
          Get z.txt from the Cornell dataset's processed-data files (the x.txt / y.txt / z.txt
          set that the second part of the dataset's README describes; not in data01..10.tar.gz)
          and place it at resources/datasets/cornell/z.txt. Without it the Cornell set has no
          object ids, and object-wise splits stop with this message.
      - name: cgd_objects.txt
        manual: true   # placed by hand instead of z.txt (both at once is an error); only object-wise splits need it
        url: https://raw.githubusercontent.com/tnikolla/robot-grasp-detection/2de3eedc9cf791dce85790ee595da7c6f740521e/cgd_objects.txt
        size: 198451
        md5: null      # the file is pinned by its sha256 below
        sha256: 112d574888b94b862db4d086cf5d9330dd7329eeede3359f51e3db324209deed
        archive: null
        extract_to: .
        instructions: >-
          The Cornell object list (one line per rectangle: image-index object-id object-name background-id),
          from tnikolla/robot-grasp-detection at commit 2de3eed (absent from that repository's later commits):
          git -C <clone> show 2de3eed:cgd_objects.txt > resources/datasets/cornell/cgd_objects.txt, or the url above.
          Its index is read as the pcd number (index 123 is pcd0123), not verified against the images
          (grasprepro.data.formats.cornell.INDEX_READING). Place it instead of z.txt, not beside it.
    layout:
      - glob: "[0-9][0-9]"
        type: dir
        count: 10
      - glob: "[0-9][0-9]/pcd[0-9][0-9][0-9][0-9]r.png"
        count: 885
        companions:   # (?P=dir): image pcdNNxx lies in folder NN, where the reader looks for it
          regex: '^(?P<dir>[0-9]{2})/pcd(?P<id>(?P=dir)[0-9]{2})r\.png$'
          paths: ["{dir}/pcd{id}.txt", "{dir}/pcd{id}cpos.txt", "{dir}/pcd{id}cneg.txt"]
      - glob: "[0-9][0-9]/pcd[0-9][0-9][0-9][0-9].txt"
        count: 885
      - glob: "[0-9][0-9]/pcd[0-9][0-9][0-9][0-9]cpos.txt"
        count: 885
      - glob: "[0-9][0-9]/pcd[0-9][0-9][0-9][0-9]cneg.txt"
        count: 885

  jacquard:
    description: Jacquard Dataset (simulated RGB-D images of about 11k objects, 1024x1024; the GR-AttNet paper says 54,000 images)
    source: >-
      https://jacquard.liris.cnrs.fr/ (registration needed). Archive names
      Jacquard_Dataset_0..11.zip from skumra/robotic-grasping utils/get_jacquard.sh.
      File naming <obj>/<i>_<obj>_RGB.png etc. from the public GR-ConvNet loader
      (utils/data/jacquard_data.py) and the project's reference notes.
      Image count: not established exactly. The dataset's site and paper say "54k images"
      (not re-read offline); the GR-AttNet paper (text before its Table 1) says 54,000
      RGB-D images. Read as rounded to the nearest thousand,
      either means at least 53,500: the lower bound used below.
    format: jacquard
    target: datasets/jacquard
    manual: true
    instructions: >-
      Register at https://jacquard.liris.cnrs.fr/, download Jacquard_Dataset_0..11.zip
      and unzip them so that the object folders sit directly in resources/datasets/jacquard/
      (resources/datasets/jacquard/<obj>/<i>_<obj>_RGB.png, _perfect_depth.tiff,
      _stereo_depth.tiff, _mask.png, _grasps.txt); if an archive unpacks into a
      Jacquard_Dataset_N/ folder, move its contents up one level.
    files:
      - name: Jacquard_Dataset_0.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_0.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_1.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_1.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_2.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_2.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_3.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_3.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_4.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_4.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_5.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_5.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_6.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_6.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_7.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_7.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_8.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_8.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_9.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_9.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_10.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_10.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
      - name: Jacquard_Dataset_11.zip
        url: https://jacquard.liris.cnrs.fr/data/Download/Jacquard_Dataset_11.zip   # needs a login
        size: null   # not established
        md5: null    # not established
        archive: zip
        extract_to: .
    layout:
      - glob: "*/*_RGB.png"   # what the reader indexes
        count: null       # not established (see source: the paper's "54,000")
        min_count: 53500  # documented lower bound: the paper's "54,000" rounded to the nearest thousand
        companions:
          regex: '^(?P<obj>[^/]+)/(?P<i>[0-9]+)_(?P=obj)_RGB\.png$'
          paths:
            - "{obj}/{i}_{obj}_grasps.txt"
            - "{obj}/{i}_{obj}_perfect_depth.tiff"
            - "{obj}/{i}_{obj}_stereo_depth.tiff"
            - "{obj}/{i}_{obj}_mask.png"
      - glob: "*/*_grasps.txt"
        count: null       # not established
        min_count: 53500  # as above
        companions:
          regex: '^(?P<obj>[^/]+)/(?P<i>[0-9]+)_(?P=obj)_grasps\.txt$'
          paths: ["{obj}/{i}_{obj}_RGB.png"]

  multi-cornell:
    description: Multi-object Cornell extension (ivalab grasp_multiObject), 96 RGB-D images
    source: >-
      https://github.com/ivalab/grasp_multiObject README: RGB-D data rgbd.tar.gz on Dropbox
      (rgb_XXXX.jpg, depth_XXXX.png); 96 annotation files annotations/rgb_XXXX_annotations.txt
      in the repository (listed at commit 8a4fa5a040eacf40f33675b7a14523064443a31c).
      GitHub archives are not byte-stable, so no md5 is recorded for the annotations.
      96 annotation files (rgb_0000..rgb_0095) with 2,904 valid rectangles (none with NaN)
      counted in the repository (it also holds 11 editor backups ending in '~'); the
      GR-AttNet paper's Table 1 text also says 96 RGB-D images and 2,904 grasp annotations.
      The README names the folder annotation/, the repository's folder is annotations/.
    format: multi
    target: datasets/multi-cornell
    manual: false
    instructions: >-
      Download rgbd.tar.gz from https://www.dropbox.com/s/hrox34p9ymw8jv7/rgbd.tar.gz?dl=0
      and unpack it in resources/datasets/multi-cornell/, and download
      https://github.com/ivalab/grasp_multiObject/archive/8a4fa5a040eacf40f33675b7a14523064443a31c.zip
      and unpack it there too.
    files:
      - name: rgbd.tar.gz
        url: https://www.dropbox.com/s/hrox34p9ymw8jv7/rgbd.tar.gz?dl=1   # README link, dl=0 -> dl=1 for the file itself
        size: null   # not established
        md5: null    # not established
        archive: tar
        extract_to: .
      - name: grasp_multiObject-8a4fa5a040eacf40f33675b7a14523064443a31c.zip
        url: https://github.com/ivalab/grasp_multiObject/archive/8a4fa5a040eacf40f33675b7a14523064443a31c.zip
        size: null   # GitHub archives are generated on request: no stable size
        md5: null    # GitHub archives are generated on request: no stable md5
        archive: zip
        extract_to: .
    layout:
      # The folder inside rgbd.tar.gz is not established: the reader's discovery looks in the
      # root and up to two folders down (rgbd/, grasp_multiObject-<commit>/annotations/).
      - discover: multi
        count: 96
        rectangles: 2904
